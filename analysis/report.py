"""A study's report on disk: ``report.html``, Table 1 in four formats, and the result tables.

:func:`anova_table` and :func:`posthoc_table` flatten a :class:`~analysis.study.StudyAnalysis`
into the long tables written as ``anova.csv`` and ``posthoc.csv``; :func:`write_report` writes
every file of ``laughlab analyze``.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.design import ITEMS, POSTHOC_METHODS
from analysis.plots import figure_png, plot_condition_means, plot_interactions
from analysis.report_html import render_html
from analysis.study import StudyAnalysis
from analysis.table import to_csv, to_html, to_latex, to_markdown

ANOVA_TABLE_COLUMNS = (
    "item",
    "source",
    "n",
    "F",
    "df1",
    "df2",
    "p",
    "np2",
    "eps_gg",
    "p_gg",
    "mauchly_W",
    "mauchly_p",
    "friedman_chi2",
    "friedman_df",
    "friedman_p",
    "kendall_W",
)
"""Columns of ``anova.csv``: one row per item and effect — ``condition`` (the one-way ANOVA,
with Friedman's test beside it), then ``role``, ``expression`` and ``role:expression``."""

POSTHOC_TABLE_COLUMNS = (
    "item",
    "method",
    "a",
    "b",
    "diff",
    "se",
    "statistic",
    "df",
    "p_unc",
    "p_adj",
    "higher",
    "stars",
    "table1",
)
"""Columns of ``posthoc.csv``: one row per item, method (the four post-hoc methods and
``wilcoxon-holm``) and pair; ``table1`` is true for the method that made Table 1's stars."""

WILCOXON = "wilcoxon-holm"


def anova_table(study: StudyAnalysis) -> pd.DataFrame:
    """Every item's ANOVAs and Friedman test as one long table (:data:`ANOVA_TABLE_COLUMNS`)."""
    frames = []
    for item, result in study.items.items():
        effects = pd.concat([result.anova, result.factorial], ignore_index=True)
        effects.insert(0, "item", item)
        friedman = result.friedman.iloc[0]
        effects.loc[0, ["friedman_chi2", "friedman_df", "friedman_p", "kendall_W"]] = [
            friedman["chi2"],
            friedman["df"],
            friedman["p"],
            friedman["kendall_W"],
        ]
        frames.append(effects)
    return pd.concat(frames, ignore_index=True).reindex(columns=list(ANOVA_TABLE_COLUMNS))


def posthoc_table(study: StudyAnalysis) -> pd.DataFrame:
    """Every item's pairs by every method as one long table (:data:`POSTHOC_TABLE_COLUMNS`)."""
    frames = []
    for item, result in study.items.items():
        tables = [*((m, result.posthoc[m]) for m in POSTHOC_METHODS), (WILCOXON, result.wilcoxon)]
        for method, table in tables:
            frame = table.copy()
            frame.insert(0, "method", method)
            frame.insert(0, "item", item)
            frame["table1"] = method == study.posthoc_method
            frames.append(frame)
    return pd.concat(frames, ignore_index=True).loc[:, list(POSTHOC_TABLE_COLUMNS)]


def write_report(study: StudyAnalysis, out: str | Path, *, source: str = "") -> list[Path]:
    """Write every file of ``laughlab analyze`` into the folder ``out`` (created if needed).

    Parameters
    ----------
    study : StudyAnalysis
        The analysis to report.
    out : str or Path
        The output folder.
    source : str
        Where the data came from, named in the report.

    Returns
    -------
    list of Path
        The files written: ``report.html``, ``table1.{md,tex,html,csv}``, ``anova.csv``,
        ``posthoc.csv``, ``condition_means.png`` and ``interactions.png``.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    order = [item for item in ITEMS if item in study.items]
    ratings = {item: study.items[item].ratings for item in order}
    figures = {
        "condition_means.png": figure_png(plot_condition_means(ratings, order=order)),
        "interactions.png": figure_png(plot_interactions(ratings, order=order)),
    }
    anova = anova_table(study)
    posthoc = posthoc_table(study)
    texts = {
        "table1.md": to_markdown(study.table1),
        "table1.tex": to_latex(study.table1),
        "table1.html": to_html(study.table1),
        "table1.csv": to_csv(study.table1),
        "anova.csv": anova.to_csv(index=False, float_format="%.10g"),
        "posthoc.csv": posthoc.to_csv(index=False, float_format="%.10g"),
        "report.html": render_html(study, anova, posthoc, figures, source=source),
    }
    written = []
    for name, text in texts.items():
        (out / name).write_text(text, encoding="utf-8")
        written.append(out / name)
    for name, data in figures.items():
        (out / name).write_bytes(data)
        written.append(out / name)
    return written
