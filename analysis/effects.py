"""Effect sizes of the condition pairs: Cohen's d_z with its exact 95% interval.

For a pair (a, b) with paired differences d = rating(a) − rating(b) of the n complete
participants, d_z = mean(d) / sd(d) and t = d_z·√n follows a noncentral t with n − 1 df and
noncentrality δ = d_z(population)·√n. The interval inverts it (Steiger & Fouladi 1997; the
method of MBESS and effectsize): the δ that put the observed t at the 97.5th and the 2.5th
percentile, divided by √n. Generalized η² (afex's ``ges``) sits beside partial η² in the ANOVA
tables of :mod:`analysis.anova`, where the sums of squares are.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import optimize, stats

from analysis.anova import _check_matrix, wide_ratings
from analysis.design import CONDITIONS, PAIRS
from analysis.errors import AnalysisError

EFFECT_COLUMNS = ("a", "b", "n", "d_z", "ci_low", "ci_high")
"""Columns of :func:`cohens_dz`: Table 1's pairs, the complete participants, d_z and its
interval (NaN where the differences do not vary)."""

_PAIR_INDEX = np.array([[CONDITIONS.index(a), CONDITIONS.index(b)] for a, b in PAIRS])


def noncentral_interval(t: float, df: float, *, level: float = 0.95) -> tuple[float, float]:
    """The noncentrality parameters (low, high) with P(T ≤ t) = (1 + level)/2 and (1 − level)/2.

    ``T`` is noncentral t with ``df`` degrees of freedom; P(T ≤ t) falls as δ grows, so the
    lower bound is the root at the upper probability.
    """
    if not 0.0 < level < 1.0:
        raise AnalysisError(f"level={level} must be between 0 and 1")
    if not np.isfinite(t) or df <= 0:
        return float("nan"), float("nan")

    # the normal approximation's spread of the estimate of δ brackets the roots
    spread = float(np.sqrt(1.0 + t**2 / (2.0 * df)))

    def bound(probability: float) -> float:
        def gap(delta: float) -> float:
            value = float(stats.nct.cdf(t, df, delta))
            if np.isnan(value):  # far in a tail, where the distribution function is 0 or 1
                value = 0.0 if delta > t else 1.0
            return value - probability

        low, high = t - 4.0 * spread, t + 4.0 * spread
        while gap(low) < 0.0:
            low -= 4.0 * spread
        while gap(high) > 0.0:
            high += 4.0 * spread
        return float(optimize.brentq(gap, low, high, xtol=1e-12, rtol=1e-14))

    return bound((1.0 + level) / 2.0), bound((1.0 - level) / 2.0)


def paired_effects_wide(ratings: np.ndarray, *, level: float = 0.95) -> pd.DataFrame:
    """Cohen's d_z of Table 1's pairs over a participants × conditions matrix (EFFECT_COLUMNS)."""
    ratings = _check_matrix(ratings)
    n = ratings.shape[0]
    differences = ratings[:, _PAIR_INDEX[:, 0]] - ratings[:, _PAIR_INDEX[:, 1]]
    mean = differences.mean(axis=0)
    sd = differences.std(axis=0, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        d_z = np.where(sd > 0, mean / sd, np.nan)
    intervals = [noncentral_interval(d * np.sqrt(n), n - 1, level=level) for d in d_z]
    low, high = (np.array(bounds) / np.sqrt(n) for bounds in zip(*intervals, strict=True))
    frame = pd.DataFrame(
        {
            "a": [a for a, _ in PAIRS],
            "b": [b for _, b in PAIRS],
            "n": n,
            "d_z": d_z,
            "ci_low": low,
            "ci_high": high,
        }
    )
    return frame.loc[:, list(EFFECT_COLUMNS)]


def cohens_dz(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
    level: float = 0.95,
) -> pd.DataFrame:
    """Cohen's d_z with its interval for Table 1's pairs of one item, long format in.

    Parameters
    ----------
    data : pd.DataFrame
        Long format, one row per participant and condition; participants missing a condition
        are left out.
    dv, within, subject : str
        Columns of the rating, the condition and the participant id.
    level : float
        Confidence level of the interval.

    Returns
    -------
    pd.DataFrame
        One row per pair (:data:`EFFECT_COLUMNS`), in Table 1's order, d_z of a − b.
    """
    return paired_effects_wide(
        wide_ratings(data, dv=dv, within=within, subject=subject), level=level
    )
