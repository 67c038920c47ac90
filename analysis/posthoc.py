"""Post-hoc comparisons of the six condition pairs, by the methods of docs/analysis.md.

``tukey-mv`` (the default), ``tukey-pooled``, ``holm`` and ``tukey-independent`` give the
t-based comparisons behind Table 1's stars; :func:`pairwise_wilcoxon_wide` gives the ordinal
check (Wilcoxon signed-rank, Holm-adjusted). Pairs come in Table 1's order
(:data:`analysis.design.PAIRS`), with ``diff`` = mean(a) − mean(b).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pandas as pd
from scipy import stats

from analysis.anova import _check_matrix, rm_anova_wide, wide_ratings
from analysis.batch import batch_holm
from analysis.design import CONDITIONS, PAIRS, POSTHOC_METHODS, PosthocMethod
from analysis.errors import AnalysisError
from analysis.studentized import studentized_range_sf

POSTHOC_COLUMNS = (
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
)
"""Columns of every post-hoc table: the pair, mean(a) − mean(b), its standard error (NaN for
Wilcoxon), the test statistic (t, or Wilcoxon's V = sum of the positive ranks of a − b), its df
(NaN for Wilcoxon), the unadjusted and adjusted p, the condition with the higher mean and the
significance stars of the adjusted p (``""`` when p ≥ .05)."""

_PAIR_INDEX = np.array([[CONDITIONS.index(a), CONDITIONS.index(b)] for a, b in PAIRS])
_K = len(CONDITIONS)


def stars(p: float) -> str:
    """``***`` for p < .001, ``**`` for p < .01, ``*`` for p < .05, else ``""`` (also for NaN)."""
    if not p < 0.05:
        return ""
    if p < 0.001:
        return "***"
    return "**" if p < 0.01 else "*"


def tukey_p(t: np.ndarray, df: float | np.ndarray, k: int = _K) -> np.ndarray:
    """Tukey-adjusted two-sided p of t statistics among ``k`` means: P(Q > |t|·√2).

    :func:`analysis.studentized.studentized_range_sf` (scipy's ``studentized_range`` within
    1e-10, R's ``ptukey`` rule above 25,000 df), one vectorised call per distinct df; zero
    differences give p = 1.
    """
    t = np.abs(np.asarray(t, dtype=float))
    df_values = np.broadcast_to(np.asarray(df, dtype=float), t.shape)
    result = np.full(t.shape, np.nan)
    for value in np.unique(df_values[~np.isnan(df_values)]):
        same = df_values == value
        result[same] = studentized_range_sf(t[same] * np.sqrt(2.0), k, float(value))
    return result


def _frame(
    ratings: np.ndarray,
    *,
    se: np.ndarray,
    statistic: np.ndarray,
    df: np.ndarray,
    p_unc: np.ndarray,
    p_adj: np.ndarray,
) -> pd.DataFrame:
    means = ratings.mean(axis=0)
    diff = means[_PAIR_INDEX[:, 0]] - means[_PAIR_INDEX[:, 1]]
    frame = pd.DataFrame(
        {
            "a": [a for a, _ in PAIRS],
            "b": [b for _, b in PAIRS],
            "diff": diff,
            "se": se,
            "statistic": statistic,
            "df": df,
            "p_unc": p_unc,
            "p_adj": p_adj,
        }
    )
    frame["higher"] = np.where(diff > 0, frame["a"], np.where(diff < 0, frame["b"], ""))
    frame["stars"] = [stars(p) for p in p_adj]
    return frame.loc[:, list(POSTHOC_COLUMNS)]


def _t_ratio(diff: np.ndarray, se: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        t = diff / se
    return np.where((diff == 0) & (se == 0), 0.0, t)


def _paired(ratings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Per pair: the differences' mean, their standard error, t and df = n − 1."""
    differences = ratings[:, _PAIR_INDEX[:, 0]] - ratings[:, _PAIR_INDEX[:, 1]]
    n = ratings.shape[0]
    diff = differences.mean(axis=0)
    se = differences.std(axis=0, ddof=1) / np.sqrt(n)
    return diff, se, _t_ratio(diff, se), float(n - 1)


def tukey_mv_wide(ratings: np.ndarray) -> pd.DataFrame:
    """Each pair's own error term (paired t, df = n − 1), Tukey-adjusted (emmeans multivariate)."""
    ratings = _check_matrix(ratings)
    _, se, t, df = _paired(ratings)
    p_unc = 2.0 * stats.t.sf(np.abs(t), df)
    return _frame(
        ratings, se=se, statistic=t, df=np.full(len(PAIRS), df), p_unc=p_unc, p_adj=tukey_p(t, df)
    )


def tukey_pooled_wide(ratings: np.ndarray) -> pd.DataFrame:
    """The ANOVA's pooled error term for all pairs, Tukey-adjusted (emmeans univariate)."""
    ratings = _check_matrix(ratings)
    n, k = ratings.shape
    ms_error = float(rm_anova_wide(ratings)["ms_error"].iloc[0])
    means = ratings.mean(axis=0)
    diff = means[_PAIR_INDEX[:, 0]] - means[_PAIR_INDEX[:, 1]]
    se = np.full(len(PAIRS), np.sqrt(2.0 * ms_error / n))
    t = _t_ratio(diff, se)
    df = float((n - 1) * (k - 1))
    p_unc = 2.0 * stats.t.sf(np.abs(t), df)
    return _frame(
        ratings, se=se, statistic=t, df=np.full(len(PAIRS), df), p_unc=p_unc, p_adj=tukey_p(t, df)
    )


def holm_wide(ratings: np.ndarray) -> pd.DataFrame:
    """Paired t-tests (df = n − 1), Holm-adjusted over the six pairs."""
    ratings = _check_matrix(ratings)
    _, se, t, df = _paired(ratings)
    p_unc = 2.0 * stats.t.sf(np.abs(t), df)
    p_adj = batch_holm(p_unc)
    return _frame(ratings, se=se, statistic=t, df=np.full(len(PAIRS), df), p_unc=p_unc, p_adj=p_adj)


def tukey_independent_wide(ratings: np.ndarray) -> pd.DataFrame:
    """Tukey HSD as if the conditions were independent groups.

    Wrong for repeated measures (it ignores the pairing); kept to compare with papers that did
    this. The numbers are those of statsmodels' ``pairwise_tukeyhsd`` and R's ``TukeyHSD`` on
    ``aov(rating ~ condition)`` (both tested), computed here directly because
    ``pairwise_tukeyhsd`` also searches a critical value that the table does not use, which
    costs more than the rest of the analysis.
    """
    ratings = _check_matrix(ratings)
    n, k = ratings.shape
    df = float(n * k - k)
    mse = float(np.sum((ratings - ratings.mean(axis=0)) ** 2) / df)
    means = ratings.mean(axis=0)
    diff = means[_PAIR_INDEX[:, 0]] - means[_PAIR_INDEX[:, 1]]
    se = np.full(len(PAIRS), np.sqrt(2.0 * mse / n))
    t = _t_ratio(diff, se)
    p_unc = 2.0 * stats.t.sf(np.abs(t), df)
    return _frame(
        ratings, se=se, statistic=t, df=np.full(len(PAIRS), df), p_unc=p_unc, p_adj=tukey_p(t, df)
    )


def pairwise_wilcoxon_wide(ratings: np.ndarray) -> pd.DataFrame:
    """Wilcoxon signed-rank tests of the pairs, Holm-adjusted: the ordinal check.

    Zero differences are dropped before ranking, and the normal approximation with continuity
    correction is used whenever ties or zeros make the exact distribution wrong, as R's
    ``wilcox.test(paired = TRUE)`` does.
    """
    ratings = _check_matrix(ratings)
    p_unc = np.ones(len(PAIRS))
    statistic = np.zeros(len(PAIRS))
    for row, (i, j) in enumerate(_PAIR_INDEX):
        differences = ratings[:, i] - ratings[:, j]
        nonzero = differences[differences != 0]
        if nonzero.size == 0:
            continue
        ranks = stats.rankdata(np.abs(nonzero))
        statistic[row] = ranks[nonzero > 0].sum()
        p_unc[row] = stats.wilcoxon(
            nonzero, zero_method="wilcox", correction=True, method=_wilcoxon_method(nonzero)
        ).pvalue
    p_adj = batch_holm(p_unc)
    nan = np.full(len(PAIRS), np.nan)
    return _frame(ratings, se=nan, statistic=statistic, df=nan, p_unc=p_unc, p_adj=p_adj)


def _wilcoxon_method(nonzero: np.ndarray) -> Literal["exact", "approx"]:
    """R's choice: exact below 50 differences without ties, else the normal approximation."""
    has_ties = np.unique(np.abs(nonzero)).size < nonzero.size
    return "exact" if nonzero.size < 50 and not has_ties else "approx"


_METHODS = {
    "tukey-mv": tukey_mv_wide,
    "tukey-pooled": tukey_pooled_wide,
    "holm": holm_wide,
    "tukey-independent": tukey_independent_wide,
}


def posthoc_wide(ratings: np.ndarray, method: PosthocMethod = "tukey-mv") -> pd.DataFrame:
    """The six pairs compared by ``method`` (one of :data:`analysis.design.POSTHOC_METHODS`)."""
    if method not in _METHODS:
        raise AnalysisError(f"posthoc method {method!r} is not one of {', '.join(POSTHOC_METHODS)}")
    return _METHODS[method](ratings)


def pairwise_posthoc(
    data: pd.DataFrame,
    *,
    method: PosthocMethod = "tukey-mv",
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
) -> pd.DataFrame:
    """Post-hoc comparisons of one item, long format in (see :func:`posthoc_wide`)."""
    return posthoc_wide(wide_ratings(data, dv=dv, within=within, subject=subject), method)


def pairwise_wilcoxon(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
) -> pd.DataFrame:
    """Pairwise Wilcoxon tests of one item, long format in (see :func:`pairwise_wilcoxon_wide`)."""
    return pairwise_wilcoxon_wide(wide_ratings(data, dv=dv, within=within, subject=subject))
