"""What a power simulation draws studies from: one ordinal model of the ratings per item.

Each participant has a latent multivariate normal vector over the four conditions (unit
variances, correlation matrix R); in each condition it is cut at that condition's thresholds into
a rating 1–5. The thresholds reproduce a rating distribution per condition (so its mean) exactly,
and R is calibrated pair by pair so that the ratings' covariance equals a target covariance: the
pilot's, or the one given by effect sizes (:mod:`analysis.power_spec`). Simulated ratings are
integers 1–5, as real ones are.

For thresholds a (condition i) and b (condition j), Cov(X_i, X_j) = Σ_a Σ_b ∫_0^ρ φ₂(a, b; r) dr
(Plackett's identity), increasing in ρ; with r = sin θ the integrand is bounded, so Gauss–Legendre
quadrature and a bracketing root search find ρ.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize, special

from analysis.cases import item_ratings
from analysis.design import CONDITIONS, ITEMS, RATING_MAX, RATING_MIN
from analysis.errors import AnalysisError

RATINGS = np.arange(RATING_MIN, RATING_MAX + 1)
"""The rating scale, 1–5."""

_K = len(CONDITIONS)
_CUTS = len(RATINGS) - 1
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(64)
_EIGEN_FLOOR = 1e-6
"""Smallest eigenvalue kept when a calibrated correlation matrix is not positive definite."""


@dataclass(frozen=True, slots=True)
class RatingModel:
    """One item's ratings: per-condition thresholds on a correlated latent normal.

    Attributes
    ----------
    item : str
        The questionnaire item.
    thresholds : np.ndarray [shape=(4, 4)]
        Per condition (``CONDITIONS`` order), the latent cut points between ratings 1|2, 2|3,
        3|4 and 4|5, non-decreasing; −∞ or +∞ where a rating has probability 0.
    correlation : np.ndarray [shape=(4, 4)]
        The latent correlation matrix, positive definite.
    """

    item: str
    thresholds: np.ndarray
    correlation: np.ndarray

    def __post_init__(self) -> None:
        if self.thresholds.shape != (_K, _CUTS) or np.isnan(self.thresholds).any():
            raise AnalysisError(f"item {self.item!r}: thresholds must be a (4, 4) array")
        if not np.all(self.thresholds[:, 1:] >= self.thresholds[:, :-1]):
            raise AnalysisError(f"item {self.item!r}: thresholds must be non-decreasing")
        if self.correlation.shape != (_K, _K) or not np.allclose(np.diag(self.correlation), 1):
            raise AnalysisError(f"item {self.item!r}: correlation must be a (4, 4) correlation")
        try:
            np.linalg.cholesky(self.correlation)
        except np.linalg.LinAlgError:
            raise AnalysisError(
                f"item {self.item!r}: correlation is not positive definite"
            ) from None

    @property
    def probabilities(self) -> np.ndarray:
        """P(rating = r) per condition, shape ``(4, 5)``."""
        cumulative = np.concatenate([special.ndtr(self.thresholds), np.ones((_K, 1))], axis=1)
        return np.diff(cumulative, axis=1, prepend=0.0)

    @property
    def means(self) -> np.ndarray:
        """Mean rating per condition, shape ``(4,)``."""
        return self.probabilities @ RATINGS

    @property
    def covariance(self) -> np.ndarray:
        """Covariance of the ratings over the conditions, shape ``(4, 4)``."""
        covariance = np.empty((_K, _K))
        for i in range(_K):
            for j in range(i, _K):
                rho = 1.0 if i == j else self.correlation[i, j]
                value = ordinal_covariance(self.thresholds[i], self.thresholds[j], rho)
                covariance[i, j] = covariance[j, i] = value
        return covariance

    def simulate(self, participants: int, studies: int, rng: np.random.Generator) -> np.ndarray:
        """Ratings of ``studies`` studies of ``participants`` each, shape ``(studies, n, 4)``.

        Integers 1–5 (``int8``), one row per participant, columns in ``CONDITIONS`` order.
        """
        factor = np.linalg.cholesky(self.correlation)
        # einsum's own loop, not BLAS: BLAS threads in every worker process would fight for cores
        latent = np.einsum("snk,jk->snj", rng.standard_normal((studies, participants, _K)), factor)
        above = latent[..., None] > self.thresholds
        return (RATING_MIN + above.sum(axis=-1)).astype(np.int8)


def ordinal_covariance(thresholds_i: np.ndarray, thresholds_j: np.ndarray, rho: float) -> float:
    """Cov(X_i, X_j) of two ratings cut from standard normals with correlation ``rho``."""
    a = thresholds_i[np.isfinite(thresholds_i)]
    b = thresholds_j[np.isfinite(thresholds_j)]
    if a.size == 0 or b.size == 0 or rho == 0:
        return 0.0
    half = np.arcsin(np.clip(rho, -1.0, 1.0)) / 2.0
    theta = half * (_NODES + 1.0)
    sine, cosine2 = np.sin(theta), np.cos(theta) ** 2
    aa, bb = a[:, None, None], b[None, :, None]
    exponent = -(aa**2 - 2.0 * aa * bb * sine + bb**2) / (2.0 * cosine2)
    return float(half * np.sum(_WEIGHTS * np.exp(exponent)) / (2.0 * np.pi))


def latent_correlation(thresholds_i: np.ndarray, thresholds_j: np.ndarray, target: float) -> float:
    """The latent ρ whose ratings have covariance ``target`` (clipped to what is reachable)."""
    if not (np.isfinite(thresholds_i).any() and np.isfinite(thresholds_j).any()):
        return 0.0  # a condition with one rating only: its correlations do not matter

    def gap(rho: float) -> float:
        return ordinal_covariance(thresholds_i, thresholds_j, rho) - target

    if gap(1.0) <= 0:
        return 1.0
    if gap(-1.0) >= 0:
        return -1.0
    return float(optimize.brentq(gap, -1.0, 1.0, xtol=1e-12))


def positive_definite(correlation: np.ndarray) -> np.ndarray:
    """``correlation`` with its eigenvalues raised to at least 1e-6, rescaled to unit diagonal.

    Pairwise calibration does not guarantee a positive definite matrix; this is the plain
    eigenvalue repair (not Higham's nearest correlation), applied only when needed.
    """
    values, vectors = np.linalg.eigh(correlation)
    if values.min() >= _EIGEN_FLOOR:
        return correlation
    repaired = (vectors * np.maximum(values, _EIGEN_FLOOR)) @ vectors.T
    scale = 1.0 / np.sqrt(np.diag(repaired))
    repaired = repaired * scale[:, None] * scale[None, :]
    return (repaired + repaired.T) / 2.0


def calibrated_model(item: str, thresholds: np.ndarray, covariance: np.ndarray) -> RatingModel:
    """The model with these thresholds whose ratings have the target ``covariance``."""
    correlation = np.eye(_K)
    for i in range(_K):
        for j in range(i + 1, _K):
            rho = latent_correlation(thresholds[i], thresholds[j], covariance[i, j])
            correlation[i, j] = correlation[j, i] = rho
    return RatingModel(item, thresholds, positive_definite(correlation))


def fit_pilot(ratings: np.ndarray, item: str) -> RatingModel:
    """The model of one item's pilot ratings: its rating distributions and its covariance.

    Parameters
    ----------
    ratings : np.ndarray [shape=(n, 4)]
        The item's complete cases (integers 1–5), columns in ``CONDITIONS`` order.
    item : str
        The item, for messages.

    The covariance matched is the pilot's with divisor n, consistent with its rating
    distributions (whose variances have that divisor).
    """
    ratings = np.asarray(ratings, dtype=float)
    if ratings.ndim != 2 or ratings.shape[1] != _K or ratings.shape[0] < 2:
        raise AnalysisError(f"item {item!r}: ratings must have shape (n >= 2, 4)")
    counts = (ratings[:, :, None] == RATINGS).sum(axis=0)
    cumulative = np.cumsum(counts, axis=1)[:, :_CUTS] / ratings.shape[0]
    thresholds = special.ndtri(cumulative)
    return calibrated_model(item, thresholds, np.cov(ratings, rowvar=False, ddof=0))


def pilot_models(responses: pd.DataFrame) -> dict[str, RatingModel]:
    """One model per item of validated responses (complete cases per item), questionnaire order."""
    per_item = item_ratings(responses)
    return {item: fit_pilot(per_item[item].ratings, item) for item in ITEMS if item in per_item}


def discretised_normal(mean: float, sd: float) -> tuple[float, float]:
    """Location and scale of the normal whose rounding to 1–5 has this mean and sd.

    The normal is cut at 1.5, 2.5, 3.5 and 4.5. Raises :class:`AnalysisError` when no such
    normal exists (an sd too large or too small for the mean).
    """
    cuts = RATINGS[:-1] + 0.5
    largest = np.sqrt((mean - RATING_MIN) * (RATING_MAX - mean))

    def moments(location: float, scale: float) -> np.ndarray:
        cumulative = np.append(special.ndtr((cuts - location) / scale), 1.0)
        probabilities = np.diff(cumulative, prepend=0.0)
        first = probabilities @ RATINGS
        variance = float(probabilities @ RATINGS**2 - first**2)
        return np.array([first, np.sqrt(max(variance, 0.0))])

    def gap(parameters: np.ndarray) -> np.ndarray:
        return moments(parameters[0], np.exp(parameters[1])) - (mean, sd)

    solution = optimize.least_squares(
        gap, x0=[mean, np.log(sd)], xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm"
    )
    if not np.all(np.abs(gap(solution.x)) < 1e-9):
        raise AnalysisError(
            f"mean={mean:g} with sd={sd:g} is not the mean and sd of ratings {RATING_MIN}–"
            f"{RATING_MAX} from a rounded normal (the sd must be below {largest:.3g} for that "
            "mean, and not much below the spread two neighbouring ratings give)"
        )
    return float(solution.x[0]), float(np.exp(solution.x[1]))


def moments_model(
    item: str, means: Mapping[str, float], sds: Mapping[str, float], correlation: float
) -> RatingModel:
    """The model of an item given per-condition means and sds and one rating correlation.

    Each condition's ratings are a normal rounded to 1–5 (:func:`discretised_normal`) with the
    given mean and sd; every pair of conditions has rating correlation ``correlation``.
    """
    thresholds = np.empty((_K, _CUTS))
    sd = np.empty(_K)
    for index, condition in enumerate(CONDITIONS):
        try:
            location, scale = discretised_normal(means[condition], sds[condition])
        except AnalysisError as error:
            raise AnalysisError(f"item {item!r}, condition {condition}: {error}") from None
        thresholds[index] = (RATINGS[:-1] + 0.5 - location) / scale
        sd[index] = sds[condition]
    covariance = correlation * np.outer(sd, sd)
    np.fill_diagonal(covariance, sd**2)
    return calibrated_model(item, thresholds, covariance)
