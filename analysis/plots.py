"""Figures of a study: condition means with within-subject confidence intervals, and the
role × expression interaction per item.

Figures are built on :class:`matplotlib.figure.Figure` directly (Agg canvas, no pyplot state),
so they can be drawn in any thread and without a display.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from scipy import stats

from analysis.cases import ItemRatings
from analysis.design import CONDITIONS, ITEM_LABELS, RATING_MAX, RATING_MIN
from analysis.errors import AnalysisError

EXPRESSION_COLOURS = {"smiles": "#4C78A8", "laughs": "#F58518"}
ROLE_LABELS = {"S": "Speaks", "L": "Listens"}
COLUMNS_PER_ROW = 3


def within_subject_ci(
    ratings: np.ndarray, *, confidence: float = 0.95
) -> tuple[np.ndarray, np.ndarray]:
    """Condition means and within-subject confidence half-widths (Cousineau–Morey).

    Each participant's ratings are centred on their own mean and shifted to the grand mean
    (Cousineau 2005), and the variance is corrected by k / (k − 1) (Morey 2008).

    Parameters
    ----------
    ratings : np.ndarray [shape=(n, k)]
        Complete cases, one row per participant.
    confidence : float
        Coverage of the intervals, in (0, 1).

    Returns
    -------
    means, half_widths : np.ndarray [shape=(k,)]
    """
    ratings = np.asarray(ratings, dtype=float)
    if ratings.ndim != 2 or ratings.shape[0] < 2 or ratings.shape[1] < 2:
        raise AnalysisError(f"ratings must have shape (n >= 2, k >= 2), got {ratings.shape}")
    if not 0 < confidence < 1:
        raise AnalysisError(f"confidence={confidence} must be in (0, 1)")
    n, k = ratings.shape
    normalised = ratings - ratings.mean(axis=1, keepdims=True) + ratings.mean()
    standard_error = normalised.std(axis=0, ddof=1) / np.sqrt(n) * np.sqrt(k / (k - 1))
    quantile = stats.t.ppf(0.5 + confidence / 2, n - 1)
    return ratings.mean(axis=0), quantile * standard_error


def _grid(count: int, *, height: float) -> tuple[Figure, list[Axes]]:
    columns = min(COLUMNS_PER_ROW, count)
    rows = -(-count // columns)
    figure = Figure(figsize=(3.6 * columns, height * rows + 0.6), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(rows, columns, squeeze=False, sharey=True).ravel().tolist()
    for extra in axes[count:]:
        extra.set_visible(False)
    return figure, axes[:count]


def _style(axes: Axes, title: str) -> None:
    axes.set_title(title, fontsize=11, fontweight="bold")
    axes.set_ylim(RATING_MIN - 0.2, RATING_MAX + 0.2)
    axes.set_yticks(range(RATING_MIN, RATING_MAX + 1))
    axes.grid(axis="y", color="#dddddd", linewidth=0.8)
    axes.set_axisbelow(True)
    for side in ("top", "right"):
        axes.spines[side].set_visible(False)


def _check(items: Mapping[str, ItemRatings], order: Sequence[str] | None) -> list[str]:
    names = list(order) if order is not None else list(items)
    absent = [name for name in names if name not in items]
    if absent or not names:
        raise AnalysisError(f"no ratings for item(s) {', '.join(absent) or '(none given)'}")
    return names


def plot_condition_means(
    items: Mapping[str, ItemRatings], *, order: Sequence[str] | None = None
) -> Figure:
    """One panel per item: the four condition means with Cousineau–Morey 95% intervals."""
    names = _check(items, order)
    figure, panels = _grid(len(names), height=2.7)
    positions = np.array([0.0, 1.0, 2.4, 3.4])  # a gap between speaking and listening
    for axes, name in zip(panels, names, strict=True):
        ratings = items[name]
        means, half = within_subject_ci(ratings.ratings)
        colours = [EXPRESSION_COLOURS["smiles" if c[1] == "S" else "laughs"] for c in CONDITIONS]
        axes.bar(
            positions, means - RATING_MIN, bottom=RATING_MIN, width=0.8, color=colours, alpha=0.85
        )
        axes.errorbar(
            positions, means, yerr=half, fmt="none", ecolor="#333333", capsize=4, linewidth=1.2
        )
        axes.set_xticks(positions, list(CONDITIONS))
        _style(axes, f"{ITEM_LABELS.get(name, name)}  (n = {ratings.n})")
    for axes in panels[::COLUMNS_PER_ROW]:
        axes.set_ylabel("Mean rating (1–5)")
    handles = [_patch(colour, f"agent {label}") for label, colour in EXPRESSION_COLOURS.items()]
    figure.legend(handles=handles, loc="outside lower center", ncols=2, frameon=False)
    figure.suptitle(
        "Condition means with within-subject 95% CIs (Cousineau–Morey)   "
        "SS/SL: agent speaks, LS/LL: agent listens",
        fontsize=11,
    )
    return figure


def _patch(colour: str, label: str) -> object:
    from matplotlib.patches import Patch

    return Patch(facecolor=colour, alpha=0.85, label=label)


def plot_interactions(
    items: Mapping[str, ItemRatings], *, order: Sequence[str] | None = None
) -> Figure:
    """One panel per item: role on the x axis, a line per expression (role × expression)."""
    names = _check(items, order)
    figure, panels = _grid(len(names), height=2.6)
    for axes, name in zip(panels, names, strict=True):
        ratings = items[name]
        means, half = within_subject_ci(ratings.ratings)
        for expression, letter, offset in (("smiles", "S", -0.04), ("laughs", "L", 0.04)):
            columns = [CONDITIONS.index(role + letter) for role in ROLE_LABELS]
            x = np.arange(len(ROLE_LABELS)) + offset
            axes.errorbar(
                x,
                means[columns],
                yerr=half[columns],
                marker="o",
                markersize=6,
                capsize=4,
                linewidth=2,
                color=EXPRESSION_COLOURS[expression],
                label=f"agent {expression}",
            )
        axes.set_xticks(
            range(len(ROLE_LABELS)), [f"agent {r.lower()}" for r in ROLE_LABELS.values()]
        )
        axes.set_xlim(-0.4, len(ROLE_LABELS) - 0.6)
        _style(axes, f"{ITEM_LABELS.get(name, name)}  (n = {ratings.n})")
    for axes in panels[::COLUMNS_PER_ROW]:
        axes.set_ylabel("Mean rating (1–5)")
    handles, labels = panels[0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncols=2, frameon=False)
    figure.suptitle("Role × expression, means with within-subject 95% CIs", fontsize=11)
    return figure


def figure_png(figure: Figure, *, dpi: int = 110) -> bytes:
    """The figure as PNG bytes."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()
