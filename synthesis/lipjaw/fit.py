"""Maximum-likelihood fit of the contextual Gaussian models from sufficient statistics (eq. 3).

For one pseudo-phoneme, Z = [W μ̄] = [Σ y Ωᵀ][Σ Ω Ωᵀ + λ R]⁻¹, with R the identity on the θ
columns and 0 on the offset (the ridge λ shrinks the gains, never the offset). Σ is the residual
scatter divided by the count.

Back-off. Classes with few frames are shrunk toward a pooled model: the pooled fit acts as a
prior worth ``prior_frames`` pseudo-frames, i.e. the solve adds τ·M to Σ Ω Ωᵀ and τ·Z₀·M to
Σ y Ωᵀ (M the pooled mean of Ω Ωᵀ per frame, Z₀ the pooled fit), and Σ = (S + τ Σ₀) / (n + τ).
A class's own data thus weighs n / (n + τ): a class without frames (``vowel`` in the default
corpus) is exactly its pooled model, a well-observed one is essentially its own MLE. The
pooled model of a class is that of its voicing group (voiced or unvoiced classes, which move
the mouth differently), itself shrunk the same way toward the fit of all classes together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.lipjaw.statistics import CGMStatistics
from synthesis.phonemes import PHONEMES, VOICED

VARIANCE_FLOOR = 1e-6
"""Added to every variance so that Σ stays invertible for a class with constant motion."""


@dataclass(frozen=True, slots=True)
class CGMParameters:
    """Fitted parameters of all classes (y = [x; Δx], Ω = [θ; 1]).

    Attributes
    ----------
    Z : np.ndarray [shape=(K, 2d, c + 1)]
        Gains on θ and the offset, per class.
    covariance : np.ndarray [shape=(K, 2d, 2d)]
    pooled_Z : np.ndarray [shape=(2, 2d, c + 1)]
        The back-off models of the voiced and of the unvoiced classes.
    prior_weight : np.ndarray [shape=(K,)]
        τ / (n_k + τ): the share of each class's fit that comes from its pooled model.
    """

    Z: np.ndarray
    covariance: np.ndarray
    pooled_Z: np.ndarray
    prior_weight: np.ndarray


@dataclass(frozen=True, slots=True)
class _Prior:
    Z: np.ndarray
    covariance: np.ndarray
    moment: np.ndarray  # mean of Ω Ωᵀ per frame
    frames: float


def _solve(
    n: float,
    y_omega: np.ndarray,
    omega_omega: np.ndarray,
    y_y: np.ndarray,
    *,
    ridge: float,
    prior: _Prior | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Z and Σ of one model from its sums, with ridge and optional prior."""
    size = omega_omega.shape[0]
    penalty = ridge * np.diag(np.r_[np.ones(size - 1), 0.0])
    lhs, rhs = omega_omega + penalty, y_omega
    tau = 0.0
    if prior is not None and prior.frames > 0:
        tau = prior.frames
        lhs = lhs + tau * prior.moment
        rhs = rhs + tau * prior.Z @ prior.moment
    if n < 1 and prior is not None:
        return prior.Z.copy(), prior.covariance.copy()
    # lstsq on the normal equations: the exact solve when they are regular, the minimum-norm
    # one when a θ column is constant within the class (voicing is always 1 for vowels).
    Z = np.linalg.lstsq(lhs, rhs.T, rcond=None)[0].T
    scatter = y_y - Z @ y_omega.T - y_omega @ Z.T + Z @ omega_omega @ Z.T
    scatter = 0.5 * (scatter + scatter.T)
    if prior is not None and tau > 0:
        covariance = (scatter + tau * prior.covariance) / (n + tau)
    else:
        covariance = scatter / max(n, 1.0)
    covariance += VARIANCE_FLOOR * np.eye(covariance.shape[0])
    return Z, covariance


def _class_fits(
    stats: CGMStatistics, *, ridge: float
) -> tuple[list[np.ndarray | None], list[np.ndarray | None]]:
    """Each class's own ridge fit and residual scatter (None for a class without frames)."""
    Zs: list[np.ndarray | None] = []
    scatters: list[np.ndarray | None] = []
    for k in range(stats.n_classes):
        n = float(stats.counts[k])
        if n < 1:
            Zs.append(None)
            scatters.append(None)
            continue
        sums = (stats.y_omega[k], stats.omega_omega[k], stats.y_y[k])
        Z, covariance = _solve(n, *sums, ridge=ridge, prior=None)
        Zs.append(Z)
        scatters.append((covariance - VARIANCE_FLOOR * np.eye(covariance.shape[0])) * n)
    return Zs, scatters


def _pooled_prior(
    stats: CGMStatistics,
    classes: list[int],
    fits: tuple[list[np.ndarray | None], list[np.ndarray | None]],
    *,
    frames: float,
    fallback: _Prior | None,
) -> _Prior | None:
    """The count-weighted average of the classes' fits, with their pooled residual covariance.

    Averaging the per-class fits (rather than regressing all frames at once) keeps the gains
    of the pooled model within the range of its classes' gains: one regression over classes
    whose mean mouth opening differs would turn those differences into an exaggerated gain.
    """
    observed = [k for k in classes if fits[0][k] is not None]
    if not observed:
        return fallback
    n, _, omega_omega, _ = stats.pooled(observed)
    Z = np.zeros_like(stats.y_omega[0])
    scatter = np.zeros_like(stats.y_y[0])
    for k in observed:
        Z += stats.counts[k] * fits[0][k]
        scatter += fits[1][k]
    Z /= n
    covariance = scatter / n + VARIANCE_FLOOR * np.eye(scatter.shape[0])
    return _Prior(Z, covariance, omega_omega / n, frames)


def global_regression(stats: CGMStatistics, *, ridge: float) -> np.ndarray:
    """One linear regression of y on Ω over all frames, classes ignored [shape=(2d, c + 1)]."""
    n, y_omega, omega_omega, y_y = stats.pooled()
    if n < 1:
        raise SynthesisError("no frames to fit the lip/jaw models (the corpus is empty)")
    return _solve(n, y_omega, omega_omega, y_y, ridge=ridge, prior=None)[0]


def voicing_groups(n_classes: int) -> tuple[list[int], list[int]]:
    """Class indices of the voiced and of the unvoiced pseudo-phonemes."""
    voiced = [k for k in range(n_classes) if k < len(PHONEMES) and PHONEMES[k] in VOICED]
    return voiced, [k for k in range(n_classes) if k not in voiced]


def solve_cgm(stats: CGMStatistics, *, ridge: float, prior_frames: float) -> CGMParameters:
    """Fit every class from ``stats`` (see the module docstring for ridge and back-off).

    Parameters
    ----------
    stats : CGMStatistics
    ridge : float
        λ ≥ 0, added to the θ diagonal of Σ Ω Ωᵀ (in frames × θ²).
    prior_frames : float
        τ ≥ 0, the weight of the pooled model in pseudo-frames (0: pure per-class MLE; a class
        without frames still takes its pooled model).

    Raises
    ------
    SynthesisError
        If the options are out of range or the statistics hold no frame at all.
    """
    if not (np.isfinite(ridge) and ridge >= 0):
        raise SynthesisError(f"ridge={ridge!r} must be >= 0")
    if not (np.isfinite(prior_frames) and prior_frames >= 0):
        raise SynthesisError(f"prior_frames={prior_frames!r} must be >= 0")
    if stats.counts.sum() < 1:
        raise SynthesisError("no frames to fit the lip/jaw models (the corpus is empty)")
    fits = _class_fits(stats, ridge=ridge)
    everything = list(range(stats.n_classes))
    overall = _pooled_prior(stats, everything, fits, frames=prior_frames, fallback=None)
    priors: dict[int, _Prior] = {}
    pooled = []
    for group in voicing_groups(stats.n_classes):
        prior = _pooled_prior(stats, group, fits, frames=prior_frames, fallback=overall)
        assert prior is not None  # the overall prior exists: some class has frames
        priors.update(dict.fromkeys(group, prior))
        pooled.append(prior.Z)
    Zs, covariances = [], []
    for k in range(stats.n_classes):
        sums = (stats.y_omega[k], stats.omega_omega[k], stats.y_y[k])
        Z, covariance = _solve(float(stats.counts[k]), *sums, ridge=ridge, prior=priors[k])
        Zs.append(Z)
        covariances.append(covariance)
    weight = np.where(
        stats.counts >= 1, prior_frames / np.maximum(stats.counts + prior_frames, 1e-300), 1.0
    )
    return CGMParameters(np.array(Zs), np.array(covariances), np.array(pooled), weight)
