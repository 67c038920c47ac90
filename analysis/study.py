"""The whole analysis of a study: every item's tests, the chosen post-hoc method and Table 1."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from analysis.anova import factorial_anova_wide, friedman_wide, rm_anova_wide
from analysis.cases import Exclusion, ItemRatings, item_ratings
from analysis.design import (
    CONDITIONS,
    ITEMS,
    POSTHOC_GATES,
    POSTHOC_METHODS,
    TABLE1_COLUMNS,
    PosthocGate,
    PosthocMethod,
)
from analysis.effects import paired_effects_wide
from analysis.errors import AnalysisError
from analysis.mixed import require_stimulus
from analysis.mixed_fit import MixedModels, mixed_models
from analysis.posthoc import pairwise_wilcoxon_wide, posthoc_wide
from analysis.table import Table1, make_table1


@dataclass(frozen=True, slots=True)
class ItemAnalysis:
    """Every test of one item.

    Attributes
    ----------
    ratings : ItemRatings
        The complete cases the tests used, and the exclusions.
    means : dict of str to float
        Condition → mean rating, in ``CONDITIONS`` order.
    anova : pd.DataFrame
        The one-way repeated-measures ANOVA (one row, ``ANOVA_COLUMNS``).
    factorial : pd.DataFrame
        The role × expression ANOVA (three rows, ``ANOVA_COLUMNS``).
    friedman : pd.DataFrame
        Friedman's test (one row, ``FRIEDMAN_COLUMNS``).
    posthoc : dict of str to pd.DataFrame
        Post-hoc method → its six pairs (``POSTHOC_COLUMNS``), for every method.
    wilcoxon : pd.DataFrame
        The pairwise Wilcoxon signed-rank tests, Holm-adjusted (``POSTHOC_COLUMNS``).
    effects : pd.DataFrame
        Cohen's d_z of the six pairs with 95% intervals (``EFFECT_COLUMNS``).
    mixed : MixedModels or None
        The linear and cumulative link mixed models (every answered row of the item), when
        asked for.
    """

    ratings: ItemRatings
    means: dict[str, float]
    anova: pd.DataFrame
    factorial: pd.DataFrame
    friedman: pd.DataFrame
    posthoc: dict[str, pd.DataFrame]
    wilcoxon: pd.DataFrame
    effects: pd.DataFrame
    mixed: MixedModels | None = None

    @property
    def item(self) -> str:
        """The questionnaire item."""
        return self.ratings.item

    @property
    def n(self) -> int:
        """Number of complete participants."""
        return self.ratings.n


@dataclass(frozen=True, slots=True)
class StudyAnalysis:
    """A study's analysis: per-item results, the post-hoc method of the stars, Table 1."""

    posthoc_method: PosthocMethod
    items: dict[str, ItemAnalysis]
    participants: tuple[str, ...]
    table1: Table1

    @property
    def exclusions(self) -> tuple[Exclusion, ...]:
        """Every participant left out of an item, item by item."""
        return tuple(e for analysis in self.items.values() for e in analysis.ratings.exclusions)

    @property
    def mixed(self) -> dict[str, MixedModels]:
        """Item → its mixed models, for the items that have them (``analyze(mixed=True)``)."""
        return {item: a.mixed for item, a in self.items.items() if a.mixed is not None}


def analyze_item(ratings: ItemRatings, *, mixed: MixedModels | None = None) -> ItemAnalysis:
    """Run every test on one item's complete cases (the mixed models, fitted on all of the
    item's answers, are passed in)."""
    matrix = ratings.ratings
    means = dict(zip(CONDITIONS, (float(m) for m in matrix.mean(axis=0)), strict=True))
    return ItemAnalysis(
        ratings=ratings,
        means=means,
        anova=rm_anova_wide(matrix),
        factorial=factorial_anova_wide(matrix),
        friedman=friedman_wide(matrix),
        posthoc={method: posthoc_wide(matrix, method) for method in POSTHOC_METHODS},
        wilcoxon=pairwise_wilcoxon_wide(matrix),
        effects=paired_effects_wide(matrix),
        mixed=mixed,
    )


def analyze(
    responses: pd.DataFrame,
    *,
    posthoc: PosthocMethod = "tukey-mv",
    columns: Sequence[str] | None = None,
    mixed: bool = False,
    gate: PosthocGate = "none",
) -> StudyAnalysis:
    """Analyse validated responses: every item, every post-hoc method, and Table 1.

    Parameters
    ----------
    responses : pd.DataFrame
        Validated responses (:func:`analysis.read_responses` or
        :func:`analysis.validate_responses`).
    posthoc : {"tukey-mv", "tukey-pooled", "holm", "tukey-independent"}
        The post-hoc method whose adjusted p-values make Table 1's stars.
    columns : sequence of str, optional
        Table 1's items, in order; by default the paper's columns that the data has.
    mixed : bool
        Also fit each item's linear and cumulative link mixed models (participants and riddles
        as random effects); the responses need a ``riddle`` column.

    Returns
    -------
    StudyAnalysis
        Items in questionnaire order.
    """
    if posthoc not in POSTHOC_METHODS:
        raise AnalysisError(
            f"posthoc method {posthoc!r} is not one of {', '.join(POSTHOC_METHODS)}"
        )
    if gate not in POSTHOC_GATES:
        raise AnalysisError(f"posthoc gate {gate!r} is not one of {', '.join(POSTHOC_GATES)}")
    if mixed:
        require_stimulus(responses)
    per_item = item_ratings(responses)
    items = {
        item: analyze_item(
            per_item[item],
            mixed=mixed_models(responses[responses["item"] == item]) if mixed else None,
        )
        for item in ITEMS
        if item in per_item
    }
    if columns is None:
        columns = [item for item in TABLE1_COLUMNS if item in items]
    table = make_table1(
        {item: result.posthoc[posthoc] for item, result in items.items()},
        columns=list(columns),
        method=posthoc,
        effects={item: result.effects for item, result in items.items()},
        anova_p=(
            {item: float(result.anova["p_gg"].iloc[0]) for item, result in items.items()}
            if gate == "anova"
            else None
        ),
    )
    participants = tuple(sorted(responses["participant"].unique()))
    return StudyAnalysis(posthoc, items, participants, table)


def _number(value: float) -> float | None:
    value = float(value)
    return None if np.isnan(value) or np.isinf(value) else value


def to_json_dict(study: StudyAnalysis) -> dict[str, object]:
    """The ``laughlab analyze --json`` document (DESIGN.md); NaN becomes ``null``."""
    anova_keys = ("F", "df1", "df2", "p", "np2", "eps_gg", "p_gg", "mauchly_W", "mauchly_p")
    items: dict[str, object] = {}
    for item, result in study.items.items():
        anova = result.anova.iloc[0]
        friedman = result.friedman.iloc[0]
        items[item] = {
            "n": result.n,
            "means": {c: _number(m) for c, m in result.means.items()},
            "anova": {key: _number(anova[key]) for key in anova_keys},
            "friedman": {"chi2": _number(friedman["chi2"]), "p": _number(friedman["p"])},
            "posthoc": [
                {
                    "a": row["a"],
                    "b": row["b"],
                    "diff": _number(row["diff"]),
                    "p_adj": _number(row["p_adj"]),
                    "higher": row["higher"],
                }
                for _, row in result.posthoc[study.posthoc_method].iterrows()
            ],
        }
    table = study.table1
    rows = [
        {"pair": pair, "cells": dict(zip(table.columns, cells, strict=True))}
        for pair, cells in zip(table.pairs, table.cells, strict=True)
    ]
    document: dict[str, object] = {
        "posthoc_method": study.posthoc_method,
        "items": items,
        "table1": {"columns": list(table.columns), "rows": rows},
    }
    if table.gate != "none":
        document["posthoc_gate"] = table.gate
    if study.mixed:
        document["mixed"] = {item: mixed_json(models) for item, models in study.mixed.items()}
    return document


def _terms(frame: pd.DataFrame, keys: Sequence[str]) -> dict[str, dict[str, float | None]]:
    return {
        str(row["term"]): {key: _number(row[key]) for key in keys} for _, row in frame.iterrows()
    }


def mixed_json(models: MixedModels) -> dict[str, object]:
    """One item's ``"mixed"`` entry of the ``--json`` document (DESIGN.md), singular flags added."""
    lmm, clmm = models.lmm, models.clmm
    return {
        "lmm": {
            "fixed": _terms(lmm.fixed, ("estimate", "se", "df", "t", "p")),
            "variances": {
                "participant": _number(lmm.variances.participant),
                "riddle": _number(lmm.variances.riddle),
                "residual": _number(
                    float("nan") if lmm.variances.residual is None else lmm.variances.residual
                ),
            },
            "reml_loglik": _number(lmm.reml_loglik),
            "singular": lmm.singular,
        },
        "clmm": {
            "thresholds": {
                str(row["threshold"]): _number(row["estimate"])
                for _, row in clmm.thresholds.iterrows()
            },
            "fixed": _terms(clmm.fixed, ("estimate", "se", "z", "p")),
            "variances": {
                "participant": _number(clmm.variances.participant),
                "riddle": _number(clmm.variances.riddle),
            },
            "loglik": _number(clmm.loglik),
            "singular": clmm.singular,
        },
    }
