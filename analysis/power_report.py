"""A power analysis as the ``laughlab power --json`` document, a text table, a CSV and a figure.

The JSON document (docs/analysis.md, "Power")::

    {"participants": [N, ...], "simulations": K, "posthoc_method": str, "gate": str,
     "seed": int,
     "significance": 0.05, "target_power": 0.8, "interval": {"method": "clopper-pearson",
     "confidence": 0.95},
     "items": {ITEM: {"means": {COND: float},
                      "anova": {"power": [..per N..], "ci": [[lo, hi], ..]},
                      "familywise": {"rate": [..], "ci": [..]},
                      "pairs": {"SL-SS": {"direction": "SL" | null, "difference": float,
                                          "power": [..], "ci": [..], "opposite": [..]}}}},
     "smallest_n_80": {ITEM: {PAIR: N | null}}}
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from analysis.design import ITEM_LABELS, PAIRS
from analysis.plots import COLUMNS_PER_ROW, figure_png
from analysis.power import SIGNIFICANCE, TARGET_POWER, PowerAnalysis

CONFIDENCE = 0.95
"""Coverage of the Monte-Carlo intervals reported."""

PAIR_COLOURS = dict(
    zip(
        (f"{a}-{b}" for a, b in PAIRS),
        ("#4C78A8", "#F58518", "#54A24B", "#E45756", "#72B7B2", "#B279A2"),
        strict=True,
    )
)


def _rounded(values: np.ndarray) -> list[float]:
    return [round(float(v), 6) for v in np.ravel(values)]


def _intervals(analysis: PowerAnalysis, counts: np.ndarray) -> list[list[float]]:
    return [_rounded(row) for row in analysis.interval(counts, CONFIDENCE)]


def power_to_json(analysis: PowerAnalysis) -> dict[str, object]:
    """The ``laughlab power --json`` document (module docstring); proportions to 6 decimals."""
    items: dict[str, object] = {}
    smallest: dict[str, dict[str, int | None]] = {}
    for item, result in analysis.items.items():
        pairs = {
            pair.pair: {
                "direction": pair.direction,
                "difference": round(pair.difference, 6),
                "power": _rounded(analysis.rate(pair.hits)),
                "ci": _intervals(analysis, pair.hits),
                "opposite": _rounded(analysis.rate(pair.opposite)),
            }
            for pair in result.pairs
        }
        items[item] = {
            "means": {c: round(m, 6) for c, m in result.means.items()},
            "anova": {
                "power": _rounded(analysis.rate(result.anova)),
                "ci": _intervals(analysis, result.anova),
            },
            "familywise": {
                "rate": _rounded(analysis.rate(result.familywise)),
                "ci": _intervals(analysis, result.familywise),
            },
            "pairs": pairs,
        }
        smallest[item] = {pair.pair: analysis.smallest_n(item, pair.pair) for pair in result.pairs}
    return {
        "participants": list(analysis.participants),
        "simulations": analysis.simulations,
        "posthoc_method": analysis.posthoc_method,
        "gate": analysis.gate,
        "seed": analysis.seed,
        "significance": SIGNIFICANCE,
        "target_power": TARGET_POWER,
        "interval": {"method": "clopper-pearson", "confidence": CONFIDENCE},
        "items": items,
        "smallest_n_80": smallest,
    }


def power_text(analysis: PowerAnalysis) -> str:
    """Per item, the power of each pair per N in percent, and the smallest N reaching 80 %."""
    sizes = "".join(f"{f'N={n}':>7}" for n in analysis.participants)
    lines = []
    for item, result in analysis.items.items():
        means = " ".join(f"{c} {m:.2f}" for c, m in result.means.items())
        lines += [f"{ITEM_LABELS.get(item, item)} ({item}): means {means}"]
        lines += [f"  {'pair':<7}{'higher':<8}{sizes}  N for 80%"]
        for pair in result.pairs:
            shown = "".join(f"{100 * v:>6.1f}%" for v in analysis.rate(pair.hits))
            smallest = analysis.smallest_n(item, pair.pair)
            direction = pair.direction or "(none)"
            reach = "-" if pair.direction is None else str(smallest or "more")
            lines.append(f"  {pair.pair:<7}{direction:<8}{shown}  {reach}")
        for label, counts in (("any pair", result.familywise), ("ANOVA", result.anova)):
            shown = "".join(f"{100 * v:>6.1f}%" for v in analysis.rate(counts))
            lines.append(f"  {label:<15}{shown}")
    widest = max(
        float(np.max(np.diff(analysis.interval(pair.hits, CONFIDENCE), axis=-1)))
        for result in analysis.items.values()
        for pair in result.pairs
    )
    gated = " after a significant ANOVA" if analysis.gate == "anova" else ""
    lines.append(
        f"{analysis.simulations} simulated studies per N, stars by {analysis.posthoc_method}"
        f"{gated} (laughlab analyze --posthoc {analysis.posthoc_method} --gate {analysis.gate}); "
        f"95% Monte-Carlo intervals at most {100 * widest:.1f} points wide (--json, power.csv)"
    )
    return "\n".join(lines) + "\n"


def power_csv(analysis: PowerAnalysis) -> str:
    """One row per item, effect (a pair, ``familywise`` or ``anova``) and N."""
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(["item", "effect", "direction", "participants", "power", "ci_low", "ci_high"])
    for item, result in analysis.items.items():
        effects = [(pair.pair, pair.direction or "", pair.hits) for pair in result.pairs]
        effects += [("familywise", "", result.familywise), ("anova", "", result.anova)]
        for effect, direction, counts in effects:
            rates, intervals = analysis.rate(counts), analysis.interval(counts, CONFIDENCE)
            for n, rate, (low, high) in zip(analysis.participants, rates, intervals, strict=True):
                writer.writerow(
                    [item, effect, direction, n, f"{rate:.6f}", f"{low:.6f}", f"{high:.6f}"]
                )
    return stream.getvalue()


def plot_power(analysis: PowerAnalysis) -> Figure:
    """Power against N per item: a line per pair with a direction, its 95% band, 80 % dashed."""
    count = len(analysis.items)
    columns = min(COLUMNS_PER_ROW, count)
    rows = -(-count // columns)
    figure = Figure(figsize=(3.6 * columns, 2.7 * rows + 0.9), layout="constrained")
    FigureCanvasAgg(figure)
    panels = figure.subplots(rows, columns, squeeze=False, sharex=True, sharey=True).ravel()
    sizes = np.asarray(analysis.participants)
    for axes, (item, result) in zip(panels, analysis.items.items(), strict=False):
        for pair in result.pairs:
            if pair.direction is None:
                continue
            colour = PAIR_COLOURS[pair.pair]
            band = analysis.interval(pair.hits, CONFIDENCE)
            axes.fill_between(sizes, band[:, 0], band[:, 1], color=colour, alpha=0.18, lw=0)
            axes.plot(
                sizes, analysis.rate(pair.hits), "o-", color=colour, ms=3, lw=1.4, label=pair.pair
            )
        axes.axhline(TARGET_POWER, color="#888888", lw=0.9, ls="--")
        axes.set_title(ITEM_LABELS.get(item, item), fontsize=11, fontweight="bold")
        axes.set_ylim(0, 1.02)
        axes.set_xticks(sizes)
        axes.grid(color="#e5e5e5", lw=0.7)
        for side in ("top", "right"):
            axes.spines[side].set_visible(False)
    for extra in panels[count:]:
        extra.set_visible(False)
    for axes in panels[(rows - 1) * columns :]:
        axes.set_xlabel("participants N")
    for axes in panels[::columns]:
        axes.set_ylabel("power")
    handles = [
        Line2D([], [], color=colour, marker="o", ms=3, lw=1.4, label=pair)
        for pair, colour in PAIR_COLOURS.items()
    ]
    figure.legend(handles=handles, loc="outside lower center", ncols=6, frameon=False, fontsize=9)
    figure.suptitle(
        f"Power of Table 1's cells by simulation ({analysis.simulations} studies per N, "
        f"{analysis.posthoc_method}{', ANOVA-gated' if analysis.gate == 'anova' else ''}, "
        "95% Monte-Carlo bands; dashed: 80%)",
        fontsize=11,
    )
    return figure


def write_power(analysis: PowerAnalysis, out: str | Path) -> list[Path]:
    """Write ``power.png`` and ``power.csv`` into ``out`` (created); returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    figure_path, table_path = out / "power.png", out / "power.csv"
    figure_path.write_bytes(figure_png(plot_power(analysis)))
    table_path.write_text(power_csv(analysis), encoding="utf-8")
    return [figure_path, table_path]
