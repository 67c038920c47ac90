"""What the two mixed models of an item share: the design, the variances, the pairwise contrasts.

Both models have the fixed effect of the condition in treatment contrasts (SS the reference:
terms ``conditionSL``, ``conditionLS``, ``conditionLL``) and crossed random intercepts of the
participant and the riddle. They use every answered row of the item: unlike the ANOVA they need
no complete cases, so a participant who skipped one condition stays in.

:func:`mixed_design` turns one item's long-format rows into a :class:`MixedDesign`;
:func:`contrast_frame` tests Table 1's pairs from a model's estimates (the models themselves are
in :mod:`analysis.linear_mixed` and :mod:`analysis.ordinal_mixed`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats

from analysis.batch import batch_holm
from analysis.design import CONDITIONS, PAIRS
from analysis.errors import AnalysisError
from analysis.posthoc import stars

TERMS = tuple(f"condition{c}" for c in CONDITIONS[1:])
"""The condition's fixed-effect terms, named as R names them (SS the reference level)."""

CONTRAST_COLUMNS = ("a", "b", "estimate", "se", "df", "statistic", "p", "p_adj", "higher", "stars")
"""Columns of a mixed model's pairwise contrasts: Table 1's pairs a − b (on the rating scale
for the LMM, the latent logit scale for the CLMM), the standard error, the df (Satterthwaite for
the LMM, NaN for the CLMM's z-test), t or z, the two-sided p, the p Holm-adjusted over the six
pairs, the condition the model puts higher and the stars of the adjusted p."""

SINGULAR_TOLERANCE = 1e-4
"""A fit is singular when a random-effect standard deviation, relative to the residual one,
is below this (lme4's ``isSingular`` default; for the CLMM the latent residual is the logistic
distribution's)."""

LOGISTIC_SD = float(np.pi / np.sqrt(3.0))
"""Standard deviation of the standard logistic distribution, the CLMM's latent residual."""


@dataclass(frozen=True, slots=True)
class MixedDesign:
    """One item's answered rows as the mixed models see them.

    Attributes
    ----------
    ratings : np.ndarray [shape=(n,)]
        The ratings.
    conditions : np.ndarray [shape=(n,)]
        Condition index of each row (0 = SS, … in ``CONDITIONS`` order).
    participant : np.ndarray [shape=(n,)]
        Index into ``participants`` of each row.
    riddle : np.ndarray [shape=(n,)]
        Index into ``riddles`` of each row.
    participants, riddles : tuple of str
        The grouping factors' levels, sorted.
    """

    ratings: np.ndarray
    conditions: np.ndarray
    participant: np.ndarray
    riddle: np.ndarray
    participants: tuple[str, ...]
    riddles: tuple[str, ...]

    def __post_init__(self) -> None:
        n = self.ratings.shape[0]
        for name in ("conditions", "participant", "riddle"):
            if getattr(self, name).shape != (n,):
                raise AnalysisError(f"{name} must have shape ({n},)")

    @property
    def n(self) -> int:
        """Number of answered rows."""
        return int(self.ratings.shape[0])

    def fixed_matrix(self, *, intercept: bool = True) -> np.ndarray:
        """Treatment-contrast design, shape (n, 4) with the intercept, (n, 3) without."""
        dummies = (self.conditions[:, None] == np.arange(1, len(CONDITIONS))[None, :]).astype(float)
        if not intercept:
            return dummies
        return np.column_stack([np.ones(self.n), dummies])

    def groups(self) -> tuple[np.ndarray, np.ndarray]:
        """One-hot matrices of the participants (n, P) and the riddles (n, R)."""
        by_participant = np.zeros((self.n, len(self.participants)))
        by_participant[np.arange(self.n), self.participant] = 1.0
        by_riddle = np.zeros((self.n, len(self.riddles)))
        by_riddle[np.arange(self.n), self.riddle] = 1.0
        return by_participant, by_riddle


@dataclass(frozen=True, slots=True)
class Variances:
    """Variance components: the random intercepts' and, for the LMM, the residual's."""

    participant: float
    riddle: float
    residual: float | None = None


def require_stimulus(data: pd.DataFrame, stimulus: str = "riddle", *, source: str = "") -> None:
    """Raise the one-line error of data without the riddle column the mixed models need."""
    if stimulus not in data.columns:
        where = f"{source}: " if source else ""
        raise AnalysisError(
            f"{where}the mixed models need a {stimulus!r} column (which riddle each answer was "
            f"about; a study database always has it), but the columns are "
            f"{', '.join(map(str, data.columns))}"
        )


def mixed_design(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
    stimulus: str = "riddle",
) -> MixedDesign:
    """One item's long-format rows as a :class:`MixedDesign` (rows without a rating dropped).

    Raises
    ------
    AnalysisError
        A column is missing (the riddle column names what it is for), a row has no riddle, a
        condition is unknown or absent, or a grouping factor has fewer than two levels.
    """
    require_stimulus(data, stimulus)
    for column in (dv, within, subject):
        if column not in data.columns:
            raise AnalysisError(f"no column {column!r} (has: {', '.join(map(str, data.columns))})")
    rows = data[data[dv].notna()]
    riddle = rows[stimulus].astype(object).where(rows[stimulus].notna(), "").astype(str).str.strip()
    if (riddle == "").any():
        where = rows.index[(riddle == "").to_numpy()][0]
        raise AnalysisError(
            f"the mixed models need a riddle for every answer; row {where} has none"
        )
    condition = rows[within].astype(str).to_numpy()
    unknown = sorted(set(condition) - set(CONDITIONS))
    if unknown:
        raise AnalysisError(f"{within}={unknown[0]!r} is not one of {', '.join(CONDITIONS)}")
    absent = [c for c in CONDITIONS if c not in set(condition)]
    if absent:
        raise AnalysisError(f"the mixed models need every condition; no answer in {absent[0]}")
    participants, participant = np.unique(rows[subject].astype(str).to_numpy(), return_inverse=True)
    riddles, riddle_index = np.unique(riddle.to_numpy(), return_inverse=True)
    for name, levels in ((subject, participants), (stimulus, riddles)):
        if len(levels) < 2:
            raise AnalysisError(f"the mixed models need at least 2 levels of {name!r}, got 1")
    return MixedDesign(
        ratings=rows[dv].to_numpy(dtype=float),
        conditions=np.array([CONDITIONS.index(c) for c in condition]),
        participant=participant.astype(int),
        riddle=riddle_index.astype(int),
        participants=tuple(str(p) for p in participants),
        riddles=tuple(str(r) for r in riddles),
    )


@dataclass(frozen=True, slots=True)
class CrossedSystem:
    """The SPD matrix [[diag(first), cross], [crossᵀ, diag(second)]], factorised.

    The random-effects matrices of two crossed intercepts have this form (participants ×
    riddles). The Schur complement of the larger diagonal block leaves one small dense inverse,
    which is much cheaper than a general factorisation of the whole matrix. Build it with
    :func:`crossed_system`.
    """

    first: np.ndarray  # the diagonal of the larger block
    scaled: np.ndarray  # cross / first, rows of the larger block
    schur_inverse: np.ndarray
    log_det: float
    swapped: bool  # whether the larger block is the second

    def _split(self, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        k = len(self.first)
        if self.swapped:
            small = right.shape[0] - k
            return right[small:], right[:small]
        return right[:k], right[k:]

    def solve(self, right: np.ndarray) -> np.ndarray:
        """The matrix's inverse times ``right`` (a vector or the rows of a matrix)."""
        big, small = self._split(right)
        weights = self.first.reshape(-1, *([1] * (right.ndim - 1)))
        x_small = self.schur_inverse @ (small - self.scaled.T @ big)
        x_big = big / weights - self.scaled @ x_small
        return np.concatenate([x_small, x_big] if self.swapped else [x_big, x_small])

    def inverse(self) -> np.ndarray:
        """The whole inverse."""
        top_right = -self.scaled @ self.schur_inverse
        top_left = np.diag(1.0 / self.first) - top_right @ self.scaled.T
        if self.swapped:
            return np.block([[self.schur_inverse, top_right.T], [top_right, top_left]])
        return np.block([[top_left, top_right], [top_right.T, self.schur_inverse]])


def crossed_system(first: np.ndarray, second: np.ndarray, cross: np.ndarray) -> CrossedSystem:
    """Factorise [[diag(first), cross], [crossᵀ, diag(second)]] (see :class:`CrossedSystem`).

    Raises
    ------
    np.linalg.LinAlgError
        The matrix is not positive definite.
    """
    swapped = len(second) > len(first)
    if swapped:
        first, second, cross = second, first, cross.T
    if np.any(first <= 0):
        raise np.linalg.LinAlgError("matrix is not positive definite")
    scaled = cross / first[:, None]
    schur = np.diag(second) - cross.T @ scaled
    sign, log_det_schur = np.linalg.slogdet(schur)
    if sign <= 0:
        raise np.linalg.LinAlgError("matrix is not positive definite")
    log_det = float(np.sum(np.log(first)) + log_det_schur)
    return CrossedSystem(first, scaled, np.linalg.inv(schur), log_det, swapped)


def pair_weights() -> np.ndarray:
    """Table 1's pairs a − b as weights over the condition terms, shape (6, 3) (SS = 0)."""
    weights = np.zeros((len(PAIRS), len(TERMS)))
    for row, (a, b) in enumerate(PAIRS):
        for condition, sign in ((a, 1.0), (b, -1.0)):
            if condition != CONDITIONS[0]:
                weights[row, CONDITIONS.index(condition) - 1] += sign
    return weights


def contrast_frame(
    estimate: np.ndarray, se: np.ndarray, df: np.ndarray | None = None
) -> pd.DataFrame:
    """Table 1's pairs from their estimates and SEs: t (with ``df``) or z tests, Holm-adjusted."""
    with np.errstate(divide="ignore", invalid="ignore"):
        statistic = estimate / se
    if df is None:
        df = np.full(len(PAIRS), np.nan)
        p = 2.0 * stats.norm.sf(np.abs(statistic))
    else:
        p = 2.0 * stats.t.sf(np.abs(statistic), df)
    finite = np.isfinite(p)
    p_adj = np.full(len(PAIRS), np.nan)
    if finite.any():
        p_adj[finite] = batch_holm(p[finite])
    frame = pd.DataFrame(
        {
            "a": [a for a, _ in PAIRS],
            "b": [b for _, b in PAIRS],
            "estimate": estimate,
            "se": se,
            "df": df,
            "statistic": statistic,
            "p": p,
            "p_adj": p_adj,
        }
    )
    frame["higher"] = np.where(estimate > 0, frame["a"], np.where(estimate < 0, frame["b"], ""))
    frame["stars"] = [stars(value) for value in p_adj]
    return frame.loc[:, list(CONTRAST_COLUMNS)]
