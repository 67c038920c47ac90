"""Analysis of the riddle study: from the responses to the paper's Table 1 and a report.

Data in
-------
A tidy responses CSV, one row per answer, columns ``participant, condition, item, rating``
(condition ∈ SS, SL, LS, LL; item ∈ ``ITEMS``; rating an integer 1–5, empty for a skipped
answer) then any of ``order, position, role, expression, riddle, rt_s, answered_at``. Or a
study SQLite database: the analysis reads the table or view named ``responses``, which has
exactly those columns (the session storage provides it as a view over its own tables).

Public API
----------
read_responses(path)
    Read and validate a tidy CSV or study database.
validate_responses(frame, *, source, row_word)
    Validate an in-memory responses table.
analyze(responses, *, posthoc, columns) -> StudyAnalysis
    Every item's tests, every post-hoc method, and Table 1.
to_json_dict(study)
    The ``laughlab analyze --json`` document.
write_report(study, out, *, source)
    ``report.html``, ``table1.{md,tex,html,csv}``, ``anova.csv``, ``posthoc.csv`` and plots.
rm_anova, factorial_anova, friedman, pairwise_posthoc, pairwise_wilcoxon, cohens_dz
    The single tests and effect sizes, long-format DataFrame in, fixed-column DataFrame out.
lmm, clmm, mixed_models
    One item's linear mixed model (lme4 + lmerTest) and cumulative link mixed model
    (ordinal::clmm) with participants and riddles as random effects, or both.
within_subject_ci, plot_condition_means, plot_interactions
    Cousineau–Morey intervals and the figures.
make_table1, to_markdown, to_latex, to_html, to_csv
    Table 1 and its renderings.
StudyAnalysis, ItemAnalysis, ItemRatings, Exclusion, Table1, LmmFit, ClmmFit, MixedModels,
Variances
    The result values.
AnalysisError
    Raised for data or options the analysis cannot use.
CONDITIONS, ITEMS, PAIRS, TABLE1_COLUMNS, POSTHOC_METHODS
    The study design.

This package depends on no other package of the project.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from analysis.errors import AnalysisError

if TYPE_CHECKING:
    from analysis.anova import factorial_anova, friedman, rm_anova
    from analysis.cases import Exclusion, ItemRatings
    from analysis.design import CONDITIONS, ITEMS, PAIRS, POSTHOC_METHODS, TABLE1_COLUMNS
    from analysis.effects import cohens_dz
    from analysis.linear_mixed import LmmFit, lmm
    from analysis.load import read_responses, validate_responses
    from analysis.mixed import Variances
    from analysis.mixed_fit import MixedModels, mixed_models
    from analysis.ordinal_mixed import ClmmFit, clmm
    from analysis.plots import plot_condition_means, plot_interactions, within_subject_ci
    from analysis.posthoc import pairwise_posthoc, pairwise_wilcoxon
    from analysis.report import write_report
    from analysis.study import ItemAnalysis, StudyAnalysis, analyze, to_json_dict
    from analysis.table import Table1, make_table1, to_csv, to_html, to_latex, to_markdown

# The statistics stack (pandas, scipy, statsmodels, matplotlib) is imported on first use, so
# that importing analysis.errors (as the command line does for every command) stays instant.
_HOMES = {
    "analysis.anova": ("factorial_anova", "friedman", "rm_anova"),
    "analysis.cases": ("Exclusion", "ItemRatings"),
    "analysis.design": ("CONDITIONS", "ITEMS", "PAIRS", "POSTHOC_METHODS", "TABLE1_COLUMNS"),
    "analysis.effects": ("cohens_dz",),
    "analysis.linear_mixed": ("LmmFit", "lmm"),
    "analysis.mixed": ("Variances",),
    "analysis.mixed_fit": ("MixedModels", "mixed_models"),
    "analysis.ordinal_mixed": ("ClmmFit", "clmm"),
    "analysis.load": ("read_responses", "validate_responses"),
    "analysis.plots": ("plot_condition_means", "plot_interactions", "within_subject_ci"),
    "analysis.posthoc": ("pairwise_posthoc", "pairwise_wilcoxon"),
    "analysis.report": ("write_report",),
    "analysis.study": ("ItemAnalysis", "StudyAnalysis", "analyze", "to_json_dict"),
    "analysis.table": ("Table1", "make_table1", "to_csv", "to_html", "to_latex", "to_markdown"),
}
_MODULE_OF = {name: module for module, names in _HOMES.items() for name in names}


def __getattr__(name: str) -> Any:
    if name not in _MODULE_OF:
        raise AttributeError(f"module 'analysis' has no attribute {name!r}")
    value = getattr(importlib.import_module(_MODULE_OF[name]), name)
    globals()[name] = value
    return value


__all__ = [
    "CONDITIONS",
    "ITEMS",
    "PAIRS",
    "POSTHOC_METHODS",
    "TABLE1_COLUMNS",
    "AnalysisError",
    "ClmmFit",
    "Exclusion",
    "ItemAnalysis",
    "ItemRatings",
    "LmmFit",
    "MixedModels",
    "StudyAnalysis",
    "Table1",
    "Variances",
    "analyze",
    "clmm",
    "cohens_dz",
    "factorial_anova",
    "friedman",
    "lmm",
    "make_table1",
    "mixed_models",
    "pairwise_posthoc",
    "pairwise_wilcoxon",
    "plot_condition_means",
    "plot_interactions",
    "read_responses",
    "rm_anova",
    "to_csv",
    "to_html",
    "to_json_dict",
    "to_latex",
    "to_markdown",
    "validate_responses",
    "within_subject_ci",
    "write_report",
]
