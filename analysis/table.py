"""The paper's Table 1: for each condition pair and item, the higher condition and its stars.

Rows are the pairs of :data:`analysis.design.PAIRS` (SL-SS, LL-LS, SS-LL, SS-LS, SL-LS, SL-LL);
each cell is the condition with the higher mean followed by ``*``, ``**`` or ``***``
(adjusted p < .05, .01, .001), or ``n.s.``. Rendered as Markdown, LaTeX (booktabs), HTML or CSV.
"""

from __future__ import annotations

import csv
import html
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import pandas as pd

from analysis.design import ITEM_LABELS, PAIRS, POSTHOC_METHODS
from analysis.errors import AnalysisError

NOT_SIGNIFICANT = "n.s."
SIGNIFICANCE = 0.05
"""The ANOVA p below which a gated table shows the item's stars."""


@dataclass(frozen=True, slots=True)
class Table1:
    """Table 1 of a study.

    Attributes
    ----------
    columns : tuple of str
        The items, in column order.
    pairs : tuple of str
        The row labels, ``"SL-SS"`` etc.
    cells : tuple of tuple of str
        ``cells[row][column]``: ``"SL**"`` or ``"n.s."``.
    method : str
        The post-hoc method whose adjusted p-values made the stars.
    notes : tuple of tuple of str
        ``notes[row][column]``: the cell's effect size (``"d_z = 0.62 [0.18, 1.05]"``), shown
        on hover in the HTML table; empty when no effect sizes were given.
    gate : str
        :data:`analysis.design.POSTHOC_GATES`: ``"anova"`` when stars were given only in items
        whose RM-ANOVA is significant.
    """

    columns: tuple[str, ...]
    pairs: tuple[str, ...]
    cells: tuple[tuple[str, ...], ...]
    method: str
    notes: tuple[tuple[str, ...], ...] = ()
    gate: str = "none"

    def __post_init__(self) -> None:
        for name, grid in (("cells", self.cells), ("notes", self.notes)):
            if name == "notes" and not grid:
                continue
            if len(grid) != len(self.pairs) or any(len(row) != len(self.columns) for row in grid):
                raise AnalysisError(
                    f"Table 1 {name} must be one row per pair and one cell per column"
                )

    def cell(self, pair: str, item: str) -> str:
        """The cell of ``pair`` (``"LL-LS"``) and ``item``."""
        return self.cells[self.pairs.index(pair)][self.columns.index(item)]


def cell_text(row: pd.Series) -> str:
    """One post-hoc row as a Table 1 cell: ``higher + stars``, or ``n.s.``."""
    return f"{row['higher']}{row['stars']}" if row["stars"] else NOT_SIGNIFICANT


def make_table1(
    posthoc: Mapping[str, pd.DataFrame],
    *,
    columns: Sequence[str],
    method: str,
    effects: Mapping[str, pd.DataFrame] | None = None,
    anova_p: Mapping[str, float] | None = None,
) -> Table1:
    """Table 1 from each item's post-hoc table (:data:`analysis.posthoc.POSTHOC_COLUMNS`).

    Parameters
    ----------
    posthoc : mapping of str to pd.DataFrame
        Item → its post-hoc table by ``method``.
    columns : sequence of str
        The items to show, in order; each must be in ``posthoc``.
    method : str
        The post-hoc method the tables come from, recorded with the table.
    effects : mapping of str to pd.DataFrame, optional
        Item → its pairs' Cohen's d_z (:data:`analysis.effects.EFFECT_COLUMNS`), for the notes.
    anova_p : mapping of str to float, optional
        Item → its RM-ANOVA's Greenhouse–Geisser p. Given, the table is gated: an item whose
        p is not below .05 shows ``n.s.`` in every pair (:data:`analysis.design.POSTHOC_GATES`).
    """
    if method not in POSTHOC_METHODS:
        raise AnalysisError(f"posthoc method {method!r} is not one of {', '.join(POSTHOC_METHODS)}")
    absent = [item for item in columns if item not in posthoc]
    if absent:
        raise AnalysisError(
            f"Table 1 column(s) {', '.join(map(repr, absent))} not in the data "
            f"(items: {', '.join(posthoc)})"
        )
    if not columns:
        raise AnalysisError("Table 1 needs at least one column")
    pairs = tuple(f"{a}-{b}" for a, b in PAIRS)
    by_item = {item: _cells_by_pair(posthoc[item]) for item in columns}
    if anova_p is not None:
        for item in columns:
            if not float(anova_p[item]) < SIGNIFICANCE:
                by_item[item] = dict.fromkeys(by_item[item], NOT_SIGNIFICANT)
    cells = tuple(tuple(by_item[item][pair] for item in columns) for pair in pairs)
    notes: tuple[tuple[str, ...], ...] = ()
    if effects is not None:
        notes_by_item = {item: _notes_by_pair(effects[item]) for item in columns}
        notes = tuple(tuple(notes_by_item[item][pair] for item in columns) for pair in pairs)
    gate = "none" if anova_p is None else "anova"
    return Table1(tuple(columns), pairs, cells, method, notes, gate)


def _cells_by_pair(table: pd.DataFrame) -> dict[str, str]:
    return {f"{row['a']}-{row['b']}": cell_text(row) for _, row in table.iterrows()}


def effect_text(row: pd.Series) -> str:
    """One pair's d_z and 95% interval: ``"d_z = 0.62 [0.18, 1.05]"`` (``–`` if undefined)."""
    values = [float(row[key]) for key in ("d_z", "ci_low", "ci_high")]
    if any(math.isnan(value) for value in values):
        return "d_z = –"
    return "d_z = {:.2f} [{:.2f}, {:.2f}]".format(*values)


def _notes_by_pair(table: pd.DataFrame) -> dict[str, str]:
    return {f"{row['a']}-{row['b']}": effect_text(row) for _, row in table.iterrows()}


def _labels(table: Table1) -> list[str]:
    return [ITEM_LABELS.get(item, item) for item in table.columns]


def to_markdown(table: Table1) -> str:
    """Table 1 as a GitHub-flavoured Markdown table."""
    header = ["Conditions", *_labels(table)]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * len(header)) + "|"]
    for pair, row in zip(table.pairs, table.cells, strict=True):
        lines.append("| " + " | ".join([pair, *row]) + " |")
    return "\n".join(lines) + "\n"


def _latex_cell(text: str) -> str:
    if text == NOT_SIGNIFICANT:
        return "n.s."
    stars = len(text) - len(text.rstrip("*"))
    return text[: len(text) - stars] + (f"$^{{{'*' * stars}}}$" if stars else "")


def to_latex(table: Table1) -> str:
    """Table 1 as a LaTeX ``tabular`` with booktabs rules (needs ``\\usepackage{booktabs}``)."""
    header = ["Conditions", *(label.replace("&", r"\&") for label in _labels(table))]
    lines = [
        r"\begin{tabular}{l" + "c" * len(table.columns) + "}",
        r"\toprule",
        " & ".join(header) + r" \\",
        r"\midrule",
    ]
    for pair, row in zip(table.pairs, table.cells, strict=True):
        lines.append(" & ".join([pair, *(_latex_cell(text) for text in row)]) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"


def to_html(table: Table1) -> str:
    """Table 1 as an HTML ``<table>`` fragment (class ``table1``); each cell's effect size, when
    the table has them, is its ``title`` (shown on hover)."""
    head = "".join(f"<th>{html.escape(label)}</th>" for label in ["Conditions", *_labels(table)])
    body = []
    notes = table.notes or tuple(("",) * len(table.columns) for _ in table.pairs)
    for pair, row, row_notes in zip(table.pairs, table.cells, notes, strict=True):
        cells = "".join(
            f'<td class="{"ns" if text == NOT_SIGNIFICANT else "sig"}"'
            + (f' title="{html.escape(f"{pair}: {note}")}"' if note else "")
            + f">{html.escape(text)}</td>"
            for text, note in zip(row, row_notes, strict=True)
        )
        body.append(f"<tr><th>{html.escape(pair)}</th>{cells}</tr>")
    return (
        f'<table class="table1">\n<thead><tr>{head}</tr></thead>\n<tbody>\n'
        + "\n".join(body)
        + "\n</tbody>\n</table>\n"
    )


def to_csv(table: Table1) -> str:
    """Table 1 as CSV: a ``pair`` column, then one column per item key."""
    stream = io.StringIO()
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(["pair", *table.columns])
    for pair, row in zip(table.pairs, table.cells, strict=True):
        writer.writerow([pair, *row])
    return stream.getvalue()
