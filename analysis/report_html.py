"""The self-contained HTML report: method statement, Table 1, result tables, plots, exclusions."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping
from types import SimpleNamespace
from typing import Any

import pandas as pd

from analysis.design import ITEM_LABELS, POSTHOC_DESCRIPTIONS, POSTHOC_METHODS
from analysis.study import StudyAnalysis
from analysis.table import to_html

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto;
       max-width: 72em; color: #222; line-height: 1.45; padding: 0 1em; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.92em; }
th, td { padding: 0.25em 0.7em; border-bottom: 1px solid #e2e2e2; text-align: right; }
th { background: #f4f4f4; } td.text, th.text { text-align: left; }
table.table1 td { text-align: center; } table.table1 td.sig { font-weight: bold; }
table.table1 td.ns { color: #888; }
img { max-width: 100%; } .note { color: #555; font-size: 0.92em; }
"""


def _p(value: float) -> str:
    if math.isnan(value):
        return "–"
    return "< .001" if value < 0.001 else f"{value:.3f}".replace("0.", ".", 1)


def _number(value: float, digits: int = 2) -> str:
    return "–" if math.isnan(value) else f"{value:.{digits}f}"


def _table(header: list[str], rows: list[list[str]], *, text_columns: int = 1) -> str:
    def cell(tag: str, index: int, content: str) -> str:
        css = ' class="text"' if index < text_columns else ""
        return f"<{tag}{css}>{html.escape(content)}</{tag}>"

    head = "".join(cell("th", i, h) for i, h in enumerate(header))
    body = "\n".join(
        "<tr>" + "".join(cell("td", i, c) for i, c in enumerate(row)) + "</tr>" for row in rows
    )
    return f"<table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n{body}\n</tbody>\n</table>\n"


def _label(item: str) -> str:
    return ITEM_LABELS.get(item, item)


def method_statement(study: StudyAnalysis) -> str:
    """The paragraph saying how every number was computed and which method made the stars."""
    method = study.posthoc_method
    return (
        "<p>Each questionnaire item was analysed separately, with the participants who answered "
        "it in all four conditions (SS, SL: agent speaks and smiles or laughs; LS, LL: agent "
        "listens and smiles or laughs); a participant missing an answer was left out of that "
        "item only. Per item: a one-way repeated-measures ANOVA over the four conditions "
        "(partial η², Mauchly's test of sphericity, Greenhouse–Geisser corrected p), the "
        "2 (role) × 2 (expression) repeated-measures ANOVA as a supplement, and Friedman's rank "
        "test with Kendall's W.</p>\n"
        f"<p><strong>Table 1's stars come from the <code>{html.escape(method)}</code> post-hoc "
        f"method:</strong> {html.escape(POSTHOC_DESCRIPTIONS[method])}. Each cell names the "
        "condition with the higher mean; * p &lt; .05, ** p &lt; .01, *** p &lt; .001 "
        "(adjusted), n.s. otherwise. Because the answers are ordinal, the pairs were also "
        "compared by Wilcoxon signed-rank tests (zero differences dropped, Holm-adjusted); "
        "disagreements with the stars are listed below Table 1.</p>\n"
    )


def _disagreements(study: StudyAnalysis) -> str:
    lines = []
    for item in study.table1.columns:
        result = study.items[item]
        chosen = result.posthoc[study.posthoc_method]
        for (_, t_row), (_, w_row) in zip(
            chosen.iterrows(), result.wilcoxon.iterrows(), strict=True
        ):
            if bool(t_row["stars"]) != bool(w_row["stars"]):
                lines.append(
                    f"{_label(item)}, {t_row['a']}-{t_row['b']}: p = {_p(t_row['p_adj'])} "
                    f"({study.posthoc_method}), Wilcoxon p = {_p(w_row['p_adj'])}"
                )
    if not lines:
        return '<p class="note">The Wilcoxon tests agree with every cell of Table 1.</p>\n'
    items = "".join(f"<li>{html.escape(line)}</li>" for line in lines)
    return f'<p class="note">Cells where the Wilcoxon tests disagree:</p><ul>{items}</ul>\n'


def _records(frame: pd.DataFrame) -> list[Any]:
    return [
        SimpleNamespace(**{str(k): v for k, v in row.items()}) for row in frame.to_dict("records")
    ]


ANOVA_HEADER = (
    "Item",
    "n",
    "F",
    "p",
    "η²p",
    "Mauchly W",
    "p (W)",
    "ε GG",
    "p GG",
    "Friedman χ²(3)",
    "p",
    "Kendall W",
)


def _anova_row(r: Any) -> list[str]:
    return [
        _label(r.item),
        str(r.n),
        f"F({r.df1:g}, {r.df2:g}) = {r.F:.2f}",
        _p(r.p),
        _number(r.np2, 3),
        _number(r.mauchly_W, 3),
        _p(r.mauchly_p),
        _number(r.eps_gg, 3),
        _p(r.p_gg),
        f"{r.friedman_chi2:.2f}",
        _p(r.friedman_p),
        _number(r.kendall_W, 3),
    ]


def _anova_section(anova: pd.DataFrame) -> str:
    rows = [_anova_row(r) for r in _records(anova[anova["source"] == "condition"])]
    factorial = [
        [_label(r.item), str(r.source), f"F(1, {r.df2:g}) = {r.F:.2f}", _p(r.p), _number(r.np2, 3)]
        for r in _records(anova[anova["source"] != "condition"])
    ]
    return (
        "<h2>Repeated-measures ANOVA and Friedman test per item</h2>\n"
        + _table(list(ANOVA_HEADER), rows)
        + "<h2>Supplement: 2 (role) × 2 (expression) ANOVA</h2>\n"
        + _table(["Item", "Effect", "F", "p", "η²p"], factorial, text_columns=2)
    )


def _posthoc_section(posthoc: pd.DataFrame, chosen: str) -> str:
    methods = [*POSTHOC_METHODS, "wilcoxon-holm"]
    wide = posthoc.pivot_table(
        index=["item", "a", "b"], columns="method", values="p_adj", sort=False
    ).reset_index()
    diffs = posthoc[posthoc["method"] == chosen].set_index(["item", "a", "b"])["diff"]
    rows = [
        [
            _label(str(r["item"])),
            f"{r['a']}-{r['b']}",
            f"{diffs[(r['item'], r['a'], r['b'])]:+.2f}",
            *(_p(r[m]) for m in methods),
        ]
        for _, r in wide.iterrows()
    ]
    header = [
        "Item",
        "Pair",
        "diff (a − b)",
        *(f"p {m}" + (" ★" if m == chosen else "") for m in methods),
    ]
    return (
        "<h2>Post-hoc comparisons: adjusted p by every method</h2>\n"
        '<p class="note">★ marks the method of Table 1. Full statistics (SE, t or V, df, '
        "unadjusted p) are in <code>posthoc.csv</code>.</p>\n"
        + _table(header, rows, text_columns=2)
    )


def _exclusions_section(study: StudyAnalysis) -> str:
    exclusions = study.exclusions
    heading = "<h2>Exclusions</h2>\n"
    if not exclusions:
        return heading + "<p>No participant was left out of any item.</p>\n"
    rows = [[_label(e.item), e.participant, e.reason] for e in exclusions]
    return (
        heading + f"<p>{len(exclusions)} participant–item exclusion(s): each participant below was "
        "left out of that item's analysis only.</p>\n"
        + _table(["Item", "Participant", "Reason"], rows, text_columns=3)
    )


def _figures(figures: Mapping[str, bytes]) -> str:
    parts = ["<h2>Plots</h2>\n"]
    for name, data in figures.items():
        encoded = base64.b64encode(data).decode("ascii")
        parts.append(
            f'<p><img alt="{html.escape(name)}" src="data:image/png;base64,{encoded}"></p>\n'
        )
    return "".join(parts)


def render_html(
    study: StudyAnalysis,
    anova: pd.DataFrame,
    posthoc: pd.DataFrame,
    figures: Mapping[str, bytes],
    *,
    source: str = "",
) -> str:
    """The whole report as one HTML document, images embedded (no external files)."""
    counts = ", ".join(f"{_label(i)} {r.n}" for i, r in study.items.items())
    origin = f" from <code>{html.escape(source)}</code>" if source else ""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>Riddle study: analysis</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        "<h1>Riddle study: analysis report</h1>\n"
        f"<p>{len(study.participants)} participants{origin}. Complete cases per item: "
        f"{html.escape(counts)}.</p>\n"
        "<h2>Method</h2>\n"
        + method_statement(study)
        + "<h2>Table 1</h2>\n"
        + to_html(study.table1)
        + _disagreements(study)
        + _anova_section(anova)
        + _posthoc_section(posthoc, study.posthoc_method)
        + _figures(figures)
        + _exclusions_section(study)
        + '<p class="note">Generated by <code>laughlab analyze</code>.</p>\n</body>\n</html>\n'
    )
