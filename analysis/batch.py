"""The RM-ANOVA and post-hoc statistics of many studies at once, equal to the per-study functions.

A power simulation (:mod:`analysis.power`) analyses some 10,000 simulated studies × 9 items.
:func:`analysis.anova.rm_anova_wide` and :func:`analysis.posthoc.posthoc_wide` build a DataFrame
per study and integrate scipy's studentized range (about 6 ms a value) for every Tukey p, which
would take hours. The functions here take a stack of complete participants × conditions matrices,
shape ``(B, n, 4)``, and return the same numbers as arrays: the same formulas, vectorised over
the stack, and the Tukey p from a Chebyshev interpolant of scipy's ``studentized_range.sf`` per
degrees of freedom (:class:`TukeySurvival`, within 1e-10 of scipy). The tests check every column
against the per-study functions to 1e-9.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.polynomial import chebyshev
from scipy import stats

from analysis.anova import orthonormal_contrasts
from analysis.design import CONDITIONS, PAIRS, POSTHOC_METHODS, PosthocMethod
from analysis.errors import AnalysisError
from analysis.studentized import studentized_range_sf

_PAIR_INDEX = np.array([[CONDITIONS.index(a), CONDITIONS.index(b)] for a, b in PAIRS])
_K = len(CONDITIONS)

TUKEY_NODES = 64
"""Chebyshev–Lobatto nodes of :class:`TukeySurvival`: within 2.5e-11 of scipy for df 3–100,000."""

TUKEY_SCALE = 3.0
"""The interpolant's variable is x = q / (q + 3): all of [0, ∞) in [0, 1), the tail smooth."""


@dataclass(frozen=True, slots=True)
class TukeySurvival:
    """P(Q > q) of the studentized range of ``k`` means with ``df`` error degrees of freedom.

    A Chebyshev interpolant in x = q / (q + 3) of
    :func:`analysis.studentized.studentized_range_sf` at :data:`TUKEY_NODES` + 1 nodes; build it
    with :func:`tukey_survival`. Calling it on t statistics gives
    :func:`analysis.posthoc.tukey_p`: P(Q > |t|·√2), 1 for t = 0, 0 for |t| = ∞.
    """

    k: int
    df: float
    coefficients: np.ndarray

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.abs(np.asarray(t, dtype=float))
        q = t * np.sqrt(2.0)
        with np.errstate(invalid="ignore"):
            x = np.where(np.isinf(q), 1.0, q / (q + TUKEY_SCALE))
        p = np.clip(chebyshev.chebval(2.0 * x - 1.0, self.coefficients), 0.0, 1.0)
        p = np.where(t == 0.0, 1.0, p)
        return np.where(np.isinf(t), 0.0, p)


@lru_cache(maxsize=64)
def tukey_survival(df: float, k: int = _K) -> TukeySurvival:
    """The interpolant of the studentized range survival function for ``(k, df)``.

    Costs about ten milliseconds (one vectorised quadrature over the nodes); cached per
    ``(df, k)``.
    """
    if not df > 0 or k < 2:
        raise AnalysisError(f"studentized range needs df > 0 and k >= 2, got df={df}, k={k}")
    nodes = 0.5 - 0.5 * np.cos(np.pi * np.arange(TUKEY_NODES + 1) / TUKEY_NODES)
    values = np.empty_like(nodes)
    values[0], values[-1] = 1.0, 0.0
    inner = nodes[1:-1]
    values[1:-1] = studentized_range_sf(TUKEY_SCALE * inner / (1.0 - inner), k, df)
    coefficients = chebyshev.chebfit(2.0 * nodes - 1.0, np.clip(values, 0.0, 1.0), TUKEY_NODES)
    return TukeySurvival(k, float(df), coefficients)


@dataclass(frozen=True, slots=True)
class BatchAnova:
    """The one-way RM-ANOVA of B studies: the columns of :func:`analysis.anova.rm_anova_wide`.

    Every attribute is an array of shape ``(B,)`` except the degrees of freedom, which all
    studies of one size share.
    """

    F: np.ndarray
    df1: float
    df2: float
    p: np.ndarray
    np2: np.ndarray
    eps_gg: np.ndarray
    p_gg: np.ndarray
    ms_error: np.ndarray


@dataclass(frozen=True, slots=True)
class BatchPosthoc:
    """The six pairs of B studies: the columns of :func:`analysis.posthoc.posthoc_wide`.

    Arrays of shape ``(B, 6)``, pairs in :data:`analysis.design.PAIRS` order, ``diff`` =
    mean(a) − mean(b); ``df`` is shared by every pair and study.
    """

    method: PosthocMethod
    diff: np.ndarray
    se: np.ndarray
    t: np.ndarray
    df: float
    p_unc: np.ndarray
    p_adj: np.ndarray


def _check_stack(ratings: np.ndarray) -> np.ndarray:
    ratings = np.asarray(ratings, dtype=float)
    if ratings.ndim != 3 or ratings.shape[2] != _K or ratings.shape[1] < 2:
        raise AnalysisError(f"ratings must have shape (B, n >= 2, 4), got {ratings.shape}")
    if np.isnan(ratings).any():
        raise AnalysisError("ratings contain missing values; use complete cases only")
    return ratings


def batch_rm_anova(ratings: np.ndarray) -> BatchAnova:
    """One-way RM-ANOVA of each study in the stack (see :func:`analysis.anova.rm_anova_wide`).

    Parameters
    ----------
    ratings : np.ndarray [shape=(B, n, 4)]
        B studies of n complete participants, columns in ``CONDITIONS`` order.
    """
    ratings = _check_stack(ratings)
    _, n, k = ratings.shape
    grand = ratings.mean(axis=(1, 2))
    centred = ratings - grand[:, None, None]
    ss_condition = n * np.sum((ratings.mean(axis=1) - grand[:, None]) ** 2, axis=1)
    ss_subject = k * np.sum((ratings.mean(axis=2) - grand[:, None]) ** 2, axis=1)
    ss_total = np.sum(centred.reshape(len(ratings), -1) ** 2, axis=1)
    ss_error = np.maximum(ss_total - ss_condition - ss_subject, 0.0)
    df1, df2 = float(k - 1), float((n - 1) * (k - 1))
    ms_error = ss_error / df2
    with np.errstate(divide="ignore", invalid="ignore"):
        f_value = (ss_condition / df1) / ms_error
        np2 = ss_condition / (ss_condition + ss_error)
    eps = batch_greenhouse_geisser(ratings)
    return BatchAnova(
        F=f_value,
        df1=df1,
        df2=df2,
        p=np.asarray(stats.f.sf(f_value, df1, df2)),
        np2=np2,
        eps_gg=eps,
        p_gg=np.asarray(stats.f.sf(f_value, eps * df1, eps * df2)),
        ms_error=ms_error,
    )


def batch_greenhouse_geisser(ratings: np.ndarray) -> np.ndarray:
    """Greenhouse–Geisser ε of each study (see :func:`analysis.anova.greenhouse_geisser`)."""
    ratings = _check_stack(ratings)
    scores = np.einsum("bnk,kc->bnc", ratings, orthonormal_contrasts(ratings.shape[2]))
    scores = scores - scores.mean(axis=1, keepdims=True)
    covariance = np.einsum("bni,bnj->bij", scores, scores) / (ratings.shape[1] - 1)
    trace = np.trace(covariance, axis1=1, axis2=2)
    denominator = (ratings.shape[2] - 1) * np.einsum("bij,bji->b", covariance, covariance)
    with np.errstate(divide="ignore", invalid="ignore"):
        eps = trace**2 / denominator
    return np.where(denominator > 0, eps, 1.0)


def batch_posthoc(
    ratings: np.ndarray, method: PosthocMethod = "tukey-mv", *, tukey: TukeySurvival | None = None
) -> BatchPosthoc:
    """The six pairs of each study by ``method`` (see :func:`analysis.posthoc.posthoc_wide`).

    Parameters
    ----------
    ratings : np.ndarray [shape=(B, n, 4)]
        B studies of n complete participants, columns in ``CONDITIONS`` order.
    method : {"tukey-mv", "tukey-pooled", "holm", "tukey-independent"}
        The post-hoc method; Wilcoxon is not offered (Table 1's stars never come from it).
    tukey : TukeySurvival, optional
        The studentized range of the method's df, when already built (worker processes get
        it with their task rather than building it again); by default :func:`tukey_survival`.
    """
    if method not in POSTHOC_METHODS:
        raise AnalysisError(f"posthoc method {method!r} is not one of {', '.join(POSTHOC_METHODS)}")
    ratings = _check_stack(ratings)
    _, n, k = ratings.shape
    means = ratings.mean(axis=1)
    diff = means[:, _PAIR_INDEX[:, 0]] - means[:, _PAIR_INDEX[:, 1]]
    estimate = diff  # what t divides: the paired methods use the mean of the differences
    df = posthoc_df(method, n)
    if method in ("tukey-mv", "holm"):
        differences = ratings[:, :, _PAIR_INDEX[:, 0]] - ratings[:, :, _PAIR_INDEX[:, 1]]
        estimate = differences.mean(axis=1)
        se = differences.std(axis=1, ddof=1) / np.sqrt(n)
    elif method == "tukey-pooled":
        ms_error = batch_rm_anova(ratings).ms_error
        se = np.repeat(np.sqrt(2.0 * ms_error / n)[:, None], len(PAIRS), axis=1)
    else:
        mse = np.sum((ratings - means[:, None, :]) ** 2, axis=(1, 2)) / df
        se = np.repeat(np.sqrt(2.0 * mse / n)[:, None], len(PAIRS), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = estimate / se
    t = np.where((estimate == 0) & (se == 0), 0.0, t)
    p_unc = 2.0 * stats.t.sf(np.abs(t), df)
    if method == "holm":
        p_adj = batch_holm(p_unc)
    else:
        if tukey is None:
            tukey = tukey_survival(df)
        if tukey.df != df or tukey.k != k:
            raise AnalysisError(f"tukey has k={tukey.k}, df={tukey.df:g}; need k={k}, df={df:g}")
        p_adj = tukey(t)
    return BatchPosthoc(method, diff, se, t, df, p_unc, p_adj)


def posthoc_df(method: PosthocMethod, participants: int) -> float:
    """The error degrees of freedom of ``method``'s t statistics with n complete participants."""
    if method in ("tukey-mv", "holm"):
        return float(participants - 1)
    if method == "tukey-pooled":
        return float((participants - 1) * (_K - 1))
    return float(participants * _K - _K)


def batch_holm(p: np.ndarray) -> np.ndarray:
    """Holm-adjusted p over the last axis (statsmodels' ``multipletests(method="holm")``)."""
    p = np.asarray(p, dtype=float)
    m = p.shape[-1]
    order = np.argsort(p, axis=-1)
    ranked = np.take_along_axis(p, order, axis=-1) * np.arange(m, 0, -1)
    adjusted = np.minimum(np.maximum.accumulate(ranked, axis=-1), 1.0)
    result = np.empty_like(adjusted)
    np.put_along_axis(result, order, adjusted, axis=-1)
    return result
