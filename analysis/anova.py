"""Omnibus tests per item: the one-way and 2 × 2 repeated-measures ANOVAs, and Friedman's test.

Each test has two forms: ``*_wide(ratings)`` over a participants × conditions matrix (columns in
:data:`analysis.design.CONDITIONS` order), which does the numerical work, and a long-format form
``test(data, dv=, within=, subject=)`` in the manner of pingouin, which drops participants
without an answer in every condition and calls the former. All return a DataFrame with fixed
columns: :data:`ANOVA_COLUMNS` or :data:`FRIEDMAN_COLUMNS`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from analysis.design import CONDITIONS
from analysis.errors import AnalysisError

ANOVA_COLUMNS = (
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
    "ms_error",
)
"""Columns of :func:`rm_anova` and :func:`factorial_anova`: the effect, the complete
participants, F with its degrees of freedom and p, partial η², generalized η² (afex's ``ges``:
the effect's sum of squares over itself plus every error term's, the participants' included;
Olejnik & Algina 2003, Bakeman 2005), the Greenhouse–Geisser ε and
corrected p, Mauchly's W and p (NaN for one-degree-of-freedom effects, which are always
spherical), and the effect's error mean square."""

FRIEDMAN_COLUMNS = ("source", "n", "chi2", "df", "p", "kendall_W")
"""Columns of :func:`friedman`: χ² (corrected for ties), its df and p, and Kendall's W."""

FACTORIAL_CONTRASTS = {
    # per-participant contrast weights over (SS, SL, LS, LL)
    "role": np.array([0.5, 0.5, -0.5, -0.5]),
    "expression": np.array([-0.5, 0.5, -0.5, 0.5]),
    "role:expression": np.array([-1.0, 1.0, 1.0, -1.0]),
}
"""The 2 × 2 design's effects as contrasts: speaks − listens, laughs − smiles, and the
difference of the laugh effect between speaking and listening."""


def wide_ratings(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
) -> np.ndarray:
    """Participants × conditions matrix of one item's complete cases.

    Parameters
    ----------
    data : pd.DataFrame
        Long format, one row per participant and condition.
    dv, within, subject : str
        Columns of the rating, the condition (values in ``CONDITIONS``) and the participant id.

    Returns
    -------
    np.ndarray [shape=(n, 4)]
        Rows sorted by participant id; participants missing a condition are left out.
    """
    for column in (dv, within, subject):
        if column not in data.columns:
            raise AnalysisError(f"no column {column!r} (has: {', '.join(map(str, data.columns))})")
    unknown = sorted(set(data[within].astype(str)) - set(CONDITIONS))
    if unknown:
        raise AnalysisError(f"{within}={unknown[0]!r} is not one of {', '.join(CONDITIONS)}")
    if data.duplicated(subset=[subject, within]).any():
        raise AnalysisError(f"more than one {dv} per {subject} and {within}")
    wide = data.pivot(index=subject, columns=within, values=dv).reindex(columns=list(CONDITIONS))
    return wide.dropna().sort_index().to_numpy(dtype=float)


def _check_matrix(ratings: np.ndarray) -> np.ndarray:
    ratings = np.asarray(ratings, dtype=float)
    if ratings.ndim != 2 or ratings.shape[1] != len(CONDITIONS) or ratings.shape[0] < 2:
        raise AnalysisError(f"ratings must have shape (n >= 2, 4), got {ratings.shape}")
    if np.isnan(ratings).any():
        raise AnalysisError("ratings contain missing values; use complete cases only")
    return ratings


def orthonormal_contrasts(k: int) -> np.ndarray:
    """Orthonormal contrasts of ``k`` levels (normalised Helmert), shape ``(k, k - 1)``."""
    helmert = np.zeros((k, k - 1))
    for j in range(1, k):
        helmert[:j, j - 1] = 1.0
        helmert[j, j - 1] = -float(j)
    return helmert / np.linalg.norm(helmert, axis=0)


def mauchly(ratings: np.ndarray) -> tuple[float, float]:
    """Mauchly's test of sphericity over the conditions; returns ``(W, p)``.

    The p-value includes the second-order term of R's ``mauchly.test`` (and ``car``), so that
    it matches R rather than the plain χ² approximation (pingouin).
    """
    ratings = _check_matrix(ratings)
    n, k = ratings.shape
    pp = k - 1
    scores = ratings @ orthonormal_contrasts(k)
    scores -= scores.mean(axis=0)
    sscp = scores.T @ scores
    trace = np.trace(sscp)
    sign, logdet = np.linalg.slogdet(sscp)
    if trace <= 0 or sign <= 0:
        return float("nan"), float("nan")
    log_w = logdet - pp * np.log(trace / pp)
    df_error = n - 1
    rho = 1 - (2 * pp**2 + pp + 2) / (6 * pp * df_error)
    # R writes "3 * p" with p = k levels where the textbook has 3 * pp; keep R's number.
    w2 = (pp + 2) * (pp - 1) * (pp - 2) * (2 * pp**3 + 6 * pp**2 + 3 * k + 2)
    w2 /= 288 * (df_error * pp * rho) ** 2
    z = -df_error * rho * log_w
    f = pp * (pp + 1) / 2 - 1
    pr1, pr2 = stats.chi2.sf(z, f), stats.chi2.sf(z, f + 4)
    return float(np.exp(log_w)), float(pr1 + w2 * (pr2 - pr1))


def greenhouse_geisser(ratings: np.ndarray) -> float:
    """Greenhouse–Geisser ε of the conditions' covariance, in [1 / (k − 1), 1]."""
    ratings = _check_matrix(ratings)
    covariance = np.cov(ratings @ orthonormal_contrasts(ratings.shape[1]), rowvar=False)
    denominator = (ratings.shape[1] - 1) * np.trace(covariance @ covariance)
    if denominator <= 0:
        return 1.0
    return float(np.trace(covariance) ** 2 / denominator)


def rm_anova_wide(ratings: np.ndarray) -> pd.DataFrame:
    """One-way repeated-measures ANOVA over the four conditions (one row, ANOVA_COLUMNS)."""
    ratings = _check_matrix(ratings)
    n, k = ratings.shape
    grand = ratings.mean()
    ss_condition = n * np.sum((ratings.mean(axis=0) - grand) ** 2)
    ss_subject = k * np.sum((ratings.mean(axis=1) - grand) ** 2)
    ss_error = max(np.sum((ratings - grand) ** 2) - ss_condition - ss_subject, 0.0)
    df1, df2 = k - 1, (n - 1) * (k - 1)
    ms_error = ss_error / df2
    with np.errstate(divide="ignore", invalid="ignore"):
        f_value = (ss_condition / df1) / ms_error
        np2 = ss_condition / (ss_condition + ss_error)
        ges = ss_condition / (ss_condition + ss_subject + ss_error)
    eps = greenhouse_geisser(ratings)
    w, w_p = mauchly(ratings)
    row = {
        "source": "condition",
        "n": n,
        "F": float(f_value),
        "df1": float(df1),
        "df2": float(df2),
        "p": float(stats.f.sf(f_value, df1, df2)),
        "np2": float(np2),
        "ges": float(ges),
        "eps_gg": eps,
        "p_gg": float(stats.f.sf(f_value, eps * df1, eps * df2)),
        "mauchly_W": w,
        "mauchly_p": w_p,
        "ms_error": float(ms_error),
    }
    return pd.DataFrame([row], columns=list(ANOVA_COLUMNS))


def factorial_anova_wide(ratings: np.ndarray) -> pd.DataFrame:
    """The 2 (role) × 2 (expression) repeated-measures ANOVA, one row per effect.

    Rows: ``role``, ``expression`` and ``role:expression``.

    Each effect has one degree of freedom, so F is the square of the paired t of its contrast,
    sphericity holds trivially (ε = 1) and partial η² = F / (F + n − 1).
    """
    ratings = _check_matrix(ratings)
    n, k = ratings.shape
    ss_subject = k * np.sum((ratings.mean(axis=1) - ratings.mean()) ** 2)
    # each effect's sum of squares and its error's, from its contrast scores
    sums = {
        source: (
            n * (ratings @ w).mean() ** 2 / np.sum(w**2),
            (n - 1) * (ratings @ w).var(ddof=1) / np.sum(w**2),
        )
        for source, w in FACTORIAL_CONTRASTS.items()
    }
    ss_errors = sum(error for _, error in sums.values())
    rows = []
    for source, weights in FACTORIAL_CONTRASTS.items():
        scores = ratings @ weights
        variance = scores.var(ddof=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            f_value = n * scores.mean() ** 2 / variance
            ges = sums[source][0] / (sums[source][0] + ss_subject + ss_errors)
        p = float(stats.f.sf(f_value, 1, n - 1))
        rows.append(
            {
                "source": source,
                "n": n,
                "F": float(f_value),
                "df1": 1.0,
                "df2": float(n - 1),
                "p": p,
                "np2": float(f_value / (f_value + n - 1)),
                "ges": float(ges),
                "eps_gg": 1.0,
                "p_gg": p,
                "mauchly_W": float("nan"),
                "mauchly_p": float("nan"),
                "ms_error": float(variance / np.sum(weights**2)),
            }
        )
    return pd.DataFrame(rows, columns=list(ANOVA_COLUMNS))


def friedman_wide(ratings: np.ndarray) -> pd.DataFrame:
    """Friedman's rank test over the conditions, tie-corrected as R's ``friedman.test``."""
    ratings = _check_matrix(ratings)
    n, k = ratings.shape
    ranks = stats.rankdata(ratings, axis=1)
    rank_sums = ranks.sum(axis=0)
    chi2 = 12.0 / (n * k * (k + 1)) * np.sum(rank_sums**2) - 3.0 * n * (k + 1)
    ties = _tie_term(ratings)
    correction = 1.0 - ties / (n * k * (k**2 - 1))
    with np.errstate(divide="ignore", invalid="ignore"):
        chi2 = chi2 / correction
    row = {
        "source": "condition",
        "n": n,
        "chi2": float(chi2),
        "df": float(k - 1),
        "p": float(stats.chi2.sf(chi2, k - 1)),
        "kendall_W": float(chi2 / (n * (k - 1))),
    }
    return pd.DataFrame([row], columns=list(FRIEDMAN_COLUMNS))


def _tie_term(ratings: np.ndarray) -> float:
    """Σ (t³ − t) over the groups of tied ratings within each participant."""
    ordered = np.sort(ratings, axis=1)
    total = 0.0
    for value in np.unique(ordered):
        counts = (ordered == value).sum(axis=1).astype(float)
        total += float(np.sum(counts**3 - counts))
    return total


def rm_anova(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
) -> pd.DataFrame:
    """One-way repeated-measures ANOVA of one item, long format in (see :func:`rm_anova_wide`)."""
    return rm_anova_wide(wide_ratings(data, dv=dv, within=within, subject=subject))


def factorial_anova(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
) -> pd.DataFrame:
    """Role × expression ANOVA of one item, long format in (see :func:`factorial_anova_wide`)."""
    return factorial_anova_wide(wide_ratings(data, dv=dv, within=within, subject=subject))


def friedman(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
) -> pd.DataFrame:
    """Friedman's test of one item, long format in (see :func:`friedman_wide`)."""
    return friedman_wide(wide_ratings(data, dv=dv, within=within, subject=subject))
