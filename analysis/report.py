"""A study's report on disk: ``report.html``, Table 1 in four formats, and the result tables.

:func:`anova_table` and :func:`posthoc_table` flatten a :class:`~analysis.study.StudyAnalysis`
into the long tables written as ``anova.csv`` and ``posthoc.csv``; :func:`write_report` writes
every file of ``laughlab analyze``.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from analysis.design import ITEMS, POSTHOC_METHODS
from analysis.mixed import CONTRAST_COLUMNS, Variances
from analysis.mixed_fit import MODEL_LABELS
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
    "ges",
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
with Friedman's test beside it), then ``role``, ``expression`` and ``role:expression``; ``np2``
is partial η², ``ges`` generalized η²."""

EFFECTS_TABLE_COLUMNS = ("item", "a", "b", "n", "d_z", "ci_low", "ci_high")
"""Columns of ``effects.csv``: Cohen's d_z of each item's pairs (a − b) with its 95% interval."""

MIXED_TABLE_COLUMNS = (
    "item",
    "model",
    "term",
    "estimate",
    "se",
    "df",
    "statistic",
    "p",
    "var_participant",
    "var_riddle",
    "var_residual",
    "loglik",
    "singular",
)
"""Columns of ``mixed.csv`` (with ``--mixed``): one row per item, model (``lmm``, ``clmm``) and
term — the LMM's ``(Intercept)`` and condition terms (t, Satterthwaite df), the CLMM's
thresholds (``1|2`` …) and condition terms (z) — with the fit's variances, log-likelihood (REML
for the LMM) and singular flag repeated on each of its rows."""

MIXED_CONTRASTS_COLUMNS = ("item", "model", *CONTRAST_COLUMNS)
"""Columns of ``mixed_contrasts.csv``: each model's Table 1 pairs, Holm-adjusted."""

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


def effects_table(study: StudyAnalysis) -> pd.DataFrame:
    """Every item's d_z per pair as one long table (:data:`EFFECTS_TABLE_COLUMNS`)."""
    frames = [result.effects.assign(item=item) for item, result in study.items.items()]
    return pd.concat(frames, ignore_index=True).loc[:, list(EFFECTS_TABLE_COLUMNS)]


def _mixed_rows(
    item: str,
    model: str,
    terms: pd.DataFrame,
    *,
    variances: Variances,
    loglik: float,
    singular: bool,
) -> pd.DataFrame:
    frame = terms.assign(
        item=item,
        model=model,
        var_participant=variances.participant,
        var_riddle=variances.riddle,
        var_residual=variances.residual if variances.residual is not None else float("nan"),
        loglik=loglik,
        singular=singular,
    )
    return frame.reindex(columns=list(MIXED_TABLE_COLUMNS))


def mixed_table(study: StudyAnalysis) -> pd.DataFrame:
    """Every item's two mixed models as one long table (:data:`MIXED_TABLE_COLUMNS`)."""
    frames = []
    for item, models in study.mixed.items():
        lmm, clmm = models.lmm, models.clmm
        lmm_terms = lmm.fixed.rename(columns={"t": "statistic"})
        clmm_terms = pd.concat(
            [
                clmm.thresholds.rename(columns={"threshold": "term"}),
                clmm.fixed.rename(columns={"z": "statistic"}),
            ]
        )
        frames.append(
            _mixed_rows(
                item,
                "lmm",
                lmm_terms,
                variances=lmm.variances,
                loglik=lmm.reml_loglik,
                singular=lmm.singular,
            )
        )
        frames.append(
            _mixed_rows(
                item,
                "clmm",
                clmm_terms,
                variances=clmm.variances,
                loglik=clmm.loglik,
                singular=clmm.singular,
            )
        )
    return pd.concat(frames, ignore_index=True)


def mixed_contrasts_table(study: StudyAnalysis) -> pd.DataFrame:
    """Every item's pairs by both mixed models (:data:`MIXED_CONTRASTS_COLUMNS`)."""
    frames = [
        models.contrasts(model).assign(item=item, model=model)
        for item, models in study.mixed.items()
        for model in MODEL_LABELS
    ]
    return pd.concat(frames, ignore_index=True).loc[:, list(MIXED_CONTRASTS_COLUMNS)]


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
        ``posthoc.csv``, ``effects.csv``, ``condition_means.png`` and ``interactions.png``, and
        with the mixed models ``mixed.csv`` and ``mixed_contrasts.csv``.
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
        "effects.csv": effects_table(study).to_csv(index=False, float_format="%.10g"),
    }
    if study.mixed:
        texts["mixed.csv"] = mixed_table(study).to_csv(index=False, float_format="%.10g")
        texts["mixed_contrasts.csv"] = mixed_contrasts_table(study).to_csv(
            index=False, float_format="%.10g"
        )
    texts["report.html"] = render_html(study, anova, posthoc, figures, source=source)
    written = []
    for name, text in texts.items():
        (out / name).write_text(text, encoding="utf-8")
        written.append(out / name)
    for name, data in figures.items():
        (out / name).write_bytes(data)
        written.append(out / name)
    return written
