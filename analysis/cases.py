"""Complete cases per item: each item's ratings as a participants × conditions matrix.

A participant without an answer in every condition of an item is left out of that item only
(listwise deletion per item), and each such exclusion is recorded with its reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from analysis.design import CONDITIONS
from analysis.errors import AnalysisError

MIN_PARTICIPANTS = 4
"""Fewest complete participants an item needs: Mauchly's test needs n − 1 ≥ k − 1 = 3."""


@dataclass(frozen=True, slots=True)
class Exclusion:
    """A participant left out of one item's analysis, and why."""

    item: str
    participant: str
    reason: str


@dataclass(frozen=True, slots=True)
class ItemRatings:
    """One item's complete cases.

    Attributes
    ----------
    item : str
        The questionnaire item.
    participants : tuple of str
        The participants with an answer in all four conditions, in sorted order.
    ratings : np.ndarray [shape=(n, 4)]
        Their ratings, one row per participant, columns in :data:`analysis.design.CONDITIONS`
        order.
    exclusions : tuple of Exclusion
        The participants left out of this item.
    """

    item: str
    participants: tuple[str, ...]
    ratings: np.ndarray
    exclusions: tuple[Exclusion, ...]

    def __post_init__(self) -> None:
        if self.ratings.shape != (len(self.participants), len(CONDITIONS)):
            raise AnalysisError(
                f"item {self.item!r}: ratings shape {self.ratings.shape} does not match "
                f"{len(self.participants)} participants × {len(CONDITIONS)} conditions"
            )

    @property
    def n(self) -> int:
        """Number of complete participants."""
        return len(self.participants)


def item_ratings(responses: pd.DataFrame) -> dict[str, ItemRatings]:
    """Split validated responses into each item's complete cases.

    Parameters
    ----------
    responses : pd.DataFrame
        Validated responses (:func:`analysis.validate_responses`).

    Returns
    -------
    dict of str to ItemRatings
        One entry per item present in the data, in the data's first-appearance order.

    Raises
    ------
    AnalysisError
        An item has fewer than four participants with an answer in all four conditions.
    """
    wide = responses.pivot(
        index=["item", "participant"], columns="condition", values="rating"
    ).reindex(columns=list(CONDITIONS))
    everyone = sorted(responses["participant"].unique())
    result: dict[str, ItemRatings] = {}
    for item in responses["item"].unique():
        result[item] = _one_item(item, wide.loc[item], everyone)
    return result


def _one_item(item: str, wide: pd.DataFrame, everyone: list[str]) -> ItemRatings:
    values = wide.to_numpy(dtype=float)
    complete = ~np.isnan(values).any(axis=1)
    exclusions = []
    for participant, row in zip(wide.index[~complete], values[~complete], strict=True):
        absent = [c for c, value in zip(CONDITIONS, row, strict=True) if np.isnan(value)]
        exclusions.append(Exclusion(item, str(participant), f"no answer for {', '.join(absent)}"))
    answered = set(wide.index)
    exclusions.extend(
        Exclusion(item, participant, "no answer for this item")
        for participant in everyone
        if participant not in answered
    )
    exclusions.sort(key=lambda exclusion: exclusion.participant)
    order = np.argsort(np.asarray(wide.index[complete], dtype=str), kind="stable")
    participants = tuple(str(p) for p in np.asarray(wide.index[complete])[order])
    if len(participants) < MIN_PARTICIPANTS:
        raise AnalysisError(
            f"item {item!r}: {len(participants)} participant(s) answered in all four conditions; "
            f"at least {MIN_PARTICIPANTS} are needed"
        )
    return ItemRatings(item, participants, values[complete][order], tuple(exclusions))
