"""Both mixed models of an item, and where their pairwise tests disagree with Table 1's stars.

:func:`mixed_models` fits the linear mixed model (:func:`analysis.linear_mixed.lmm`) and the
cumulative link mixed model (:func:`analysis.ordinal_mixed.clmm`) to one item's answers;
:func:`disagreements` lists the Table 1 cells where a model's Holm-adjusted pairwise test says
otherwise (significant or not at .05, and which condition is higher).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import pandas as pd
from threadpoolctl import threadpool_limits

from analysis.linear_mixed import LmmFit, lmm_design
from analysis.mixed import mixed_design
from analysis.ordinal_mixed import ClmmFit, clmm_design
from analysis.table import NOT_SIGNIFICANT, Table1, cell_text

MODEL_LABELS = {"lmm": "LMM", "clmm": "CLMM"}
"""How the report names the two models."""


@dataclass(frozen=True, slots=True)
class MixedModels:
    """The two mixed models of one item."""

    lmm: LmmFit
    clmm: ClmmFit

    def contrasts(self, model: str) -> pd.DataFrame:
        """The pairwise contrasts of ``"lmm"`` or ``"clmm"``."""
        return {"lmm": self.lmm.contrasts, "clmm": self.clmm.contrasts}[model]


@dataclass(frozen=True, slots=True)
class Disagreement:
    """A Table 1 cell where a mixed model's pairwise test says otherwise."""

    item: str
    pair: str
    model: str
    table1: str
    mixed: str


def mixed_models(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
    stimulus: str = "riddle",
) -> MixedModels:
    """The LMM and the CLMM of one item, long format in (every answered row).

    Parameters
    ----------
    data : pd.DataFrame
        One row per answer of one item; rows without a rating are dropped.
    dv, within, subject, stimulus : str
        Columns of the rating, the condition, the participant id and the riddle id.
    """
    design = mixed_design(data, dv=dv, within=within, subject=subject, stimulus=stimulus)
    # The matrices are tiny: BLAS threads only add their synchronisation (tens of times slower
    # on a busy two-core machine).
    with threadpool_limits(1, user_api="blas"):
        return MixedModels(lmm=lmm_design(design), clmm=clmm_design(design))


def disagreements(table: Table1, mixed: Mapping[str, MixedModels]) -> list[Disagreement]:
    """Table 1's cells (items in ``mixed``) where the LMM or the CLMM disagrees with the stars.

    A cell agrees when both call the pair not significant, or both call it significant with
    the same condition higher; the number of stars may differ.
    """
    found = []
    for item in table.columns:
        if item not in mixed:
            continue
        for model in MODEL_LABELS:
            for _, row in mixed[item].contrasts(model).iterrows():
                pair = f"{row['a']}-{row['b']}"
                ours, theirs = table.cell(pair, item), cell_text(row)
                if _verdict(ours) != _verdict(theirs):
                    found.append(Disagreement(item, pair, model, ours, theirs))
    return found


def _verdict(cell: str) -> str:
    return cell if cell == NOT_SIGNIFICANT else cell.rstrip("*")
