"""The linear mixed model of one item, as ``lme4::lmer`` + ``lmerTest`` fit it.

``rating ~ condition + (1 | participant) + (1 | riddle)``, REML, treatment contrasts (SS the
reference). The random-effect standard deviations relative to the residual one,
θ = (σ_participant / σ, σ_riddle / σ), are lme4's parameters; the REML deviance is profiled over
β and σ and computed in the space of the random effects (q = participants + riddles), so a fit
costs the same for any number of rows:

    V = I + Z Λ Λ' Z',   M = Λ Z'Z Λ + I,   log|V| = log|M|,
    d(θ) = log|M| + log|X'V⁻¹X| + (n − p)(1 + log(2π r² / (n − p))),

with r² = (y − Xβ̂)'V⁻¹(y − Xβ̂). It is minimised over the variances φ = θ² ≥ 0 with its exact
gradient (L-BFGS-B, then Newton steps), so a variance at its bound is exactly 0 and the fit is
reported as singular (lme4's ``isSingular``: some θ < 1e-4).

Satterthwaite's degrees of freedom follow lmerTest: the Hessian of the REML deviance in
(θ, σ) — here exact rather than numDeriv's — gives the asymptotic covariance A = 2 H⁻¹ of the
variance parameters (over the eigenvalues above 1e-8), and for a contrast L of the fixed
effects, with g_k = ∂(L' Cov(β̂) L)/∂(θ, σ)_k, df = 2 (L' Cov(β̂) L)² / (g' A g).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize, stats

from analysis.errors import AnalysisError
from analysis.mixed import (
    SINGULAR_TOLERANCE,
    TERMS,
    MixedDesign,
    Variances,
    contrast_frame,
    crossed_system,
    mixed_design,
    pair_weights,
)

LMM_FIXED_COLUMNS = ("term", "estimate", "se", "df", "t", "p")
"""Columns of :attr:`LmmFit.fixed`: ``(Intercept)`` then the condition terms, as lmerTest's
``summary(fit)$coefficients`` (Satterthwaite df)."""

EIGENVALUE_TOLERANCE = 1e-8
"""lmerTest's tolerance on the eigenvalues of the variance parameters' Hessian."""


@dataclass(frozen=True, slots=True)
class LmmFit:
    """A fitted linear mixed model of one item.

    Attributes
    ----------
    fixed : pd.DataFrame
        The fixed effects (:data:`LMM_FIXED_COLUMNS`), one row per term.
    contrasts : pd.DataFrame
        Table 1's pairs (:data:`analysis.mixed.CONTRAST_COLUMNS`), Satterthwaite df.
    variances : Variances
        Participant, riddle and residual variances.
    reml_loglik : float
        The REML log-likelihood (``logLik(fit)``).
    theta : tuple of float
        The relative standard deviations (participant, riddle).
    singular : bool
        Whether some θ is below :data:`analysis.mixed.SINGULAR_TOLERANCE`.
    n_obs, n_participants, n_riddles : int
        Rows and grouping levels used.
    """

    fixed: pd.DataFrame
    contrasts: pd.DataFrame
    variances: Variances
    reml_loglik: float
    theta: tuple[float, float]
    singular: bool
    n_obs: int
    n_participants: int
    n_riddles: int

    @property
    def at_zero(self) -> tuple[str, ...]:
        """The random effects whose variance is on its boundary (what makes the fit singular)."""
        groups = ("participant", "riddle")
        return tuple(g for g, t in zip(groups, self.theta, strict=True) if t < SINGULAR_TOLERANCE)


@dataclass(frozen=True, slots=True)
class _Crossproducts:
    """The design's cross-products, fixed for a fit: everything the deviance needs."""

    ZtZ: np.ndarray
    ZtX: np.ndarray
    Zty: np.ndarray
    XtX: np.ndarray
    Xty: np.ndarray
    yty: float
    counts: tuple[np.ndarray, np.ndarray, np.ndarray]  # rows per participant, per riddle, both
    blocks: tuple[slice, slice]
    n: int
    p: int


@dataclass(frozen=True, slots=True)
class _Reml:
    """The REML pieces at one φ (generalised least squares given the variances)."""

    deviance: float
    beta: np.ndarray
    r2: float
    C: np.ndarray  # (X'V⁻¹X)⁻¹
    ZtViX: np.ndarray
    ZtPZ: np.ndarray
    ZtPy: np.ndarray


def _crossproducts(design: MixedDesign) -> _Crossproducts:
    X = design.fixed_matrix()
    by_participant, by_riddle = design.groups()
    Z = np.column_stack([by_participant, by_riddle])
    y = design.ratings
    n_p = by_participant.shape[1]
    blocks = (slice(0, n_p), slice(n_p, Z.shape[1]))
    ZtZ = Z.T @ Z
    counts = (np.diag(ZtZ)[blocks[0]], np.diag(ZtZ)[blocks[1]], ZtZ[blocks[0], blocks[1]])
    return _Crossproducts(
        ZtZ, Z.T @ X, Z.T @ y, X.T @ X, X.T @ y, float(y @ y), counts, blocks, design.n, X.shape[1]
    )


def _reml(phi: np.ndarray, cp: _Crossproducts) -> _Reml:
    """Profiled REML deviance and its pieces at the relative variances ``phi`` (≥ 0)."""
    theta = np.sqrt(np.clip(phi, 0.0, None))
    by_participant, by_riddle, both = cp.counts
    M = crossed_system(
        1.0 + theta[0] ** 2 * by_participant,
        1.0 + theta[1] ** 2 * by_riddle,
        theta[0] * theta[1] * both,
    )
    M_inverse, log_det_M = M.inverse(), M.log_det
    lam = np.repeat(theta, [block.stop - block.start for block in cp.blocks])
    inner = lam[:, None] * M_inverse * lam[None, :]  # Λ M⁻¹ Λ, so that V⁻¹ = I − Z inner Z'
    ZtZ_inner = cp.ZtZ @ inner
    XtViX = cp.XtX - cp.ZtX.T @ inner @ cp.ZtX
    XtViy = cp.Xty - cp.ZtX.T @ inner @ cp.Zty
    yViy = cp.yty - float(cp.Zty @ inner @ cp.Zty)
    ZtViZ = cp.ZtZ - ZtZ_inner @ cp.ZtZ
    ZtViX = cp.ZtX - ZtZ_inner @ cp.ZtX
    ZtViy = cp.Zty - ZtZ_inner @ cp.Zty
    C = np.linalg.inv(XtViX)
    beta = C @ XtViy
    r2 = max(yViy - float(beta @ XtViy), 1e-300)
    dof = cp.n - cp.p
    deviance = (
        log_det_M + np.linalg.slogdet(XtViX)[1] + dof * (1.0 + np.log(2.0 * np.pi * r2 / dof))
    )
    ZtPZ = ZtViZ - ZtViX @ C @ ZtViX.T
    ZtPy = ZtViy - ZtViX @ beta
    return _Reml(float(deviance), beta, r2, C, ZtViX, ZtPZ, ZtPy)


def _derivatives(
    fit: _Reml, cp: _Crossproducts
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """In φ: ∂(log|V| + log|X'V⁻¹X|), its second derivatives, ∂r², ∂²r² (each by block)."""
    k = len(cp.blocks)
    f1, r1 = np.zeros(k), np.zeros(k)
    f2, r2 = np.zeros((k, k)), np.zeros((k, k))
    for i, bi in enumerate(cp.blocks):
        f1[i] = np.trace(fit.ZtPZ[bi, bi])
        r1[i] = -float(fit.ZtPy[bi] @ fit.ZtPy[bi])
        for j, bj in enumerate(cp.blocks):
            f2[i, j] = -float(np.sum(fit.ZtPZ[bi, bj] ** 2))
            r2[i, j] = 2.0 * float(fit.ZtPy[bi] @ fit.ZtPZ[bi, bj] @ fit.ZtPy[bj])
    return f1, f2, r1, r2


def _profiled_gradient(fit: _Reml, cp: _Crossproducts) -> tuple[np.ndarray, np.ndarray]:
    """Gradient and Hessian of the profiled REML deviance in φ."""
    f1, f2, r1, r2 = _derivatives(fit, cp)
    dof = cp.n - cp.p
    gradient = f1 + dof * r1 / fit.r2
    hessian = f2 + dof * (r2 / fit.r2 - np.outer(r1, r1) / fit.r2**2)
    return gradient, hessian


def _minimise(cp: _Crossproducts) -> np.ndarray:
    """The REML estimate of φ: L-BFGS-B from lme4's start (θ = 1), then Newton on free φ."""

    def objective(phi: np.ndarray) -> tuple[float, np.ndarray]:
        fit = _reml(phi, cp)
        return fit.deviance, _profiled_gradient(fit, cp)[0]

    result = optimize.minimize(
        objective,
        np.ones(len(cp.blocks)),
        jac=True,
        method="L-BFGS-B",
        bounds=[(0.0, None)] * len(cp.blocks),
        options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 500},
    )
    phi = np.clip(result.x, 0.0, None)
    for _ in range(8):
        fit = _reml(phi, cp)
        gradient, hessian = _profiled_gradient(fit, cp)
        free = (phi > 0) | (gradient < 0)
        if not free.any() or np.max(np.abs(gradient[free])) < 1e-12:
            break
        try:
            step = np.linalg.solve(hessian[np.ix_(free, free)], gradient[free])
        except np.linalg.LinAlgError:
            break
        trial = phi.copy()
        trial[free] = np.clip(phi[free] - step, 0.0, None)
        if _reml(trial, cp).deviance > fit.deviance + 1e-12:
            break
        phi = trial
    return phi


def _satterthwaite(
    fit: _Reml, cp: _Crossproducts, theta: np.ndarray, sigma: float
) -> tuple[np.ndarray, list[np.ndarray]]:
    """lmerTest's A = 2 H⁻¹ over (θ, σ) and the Jacobian of Cov(β̂) = σ² C, one matrix each."""
    f1, f2, r1, r2 = _derivatives(fit, cp)
    k = len(theta)
    s2 = sigma**2
    hessian = np.zeros((k + 1, k + 1))
    hessian[:k, :k] = 4.0 * np.outer(theta, theta) * (f2 + r2 / s2) + 2.0 * np.diag(f1 + r1 / s2)
    hessian[:k, k] = hessian[k, :k] = -4.0 * theta * r1 / sigma**3
    hessian[k, k] = 6.0 * fit.r2 / sigma**4 - 2.0 * (cp.n - cp.p) / s2
    values, vectors = np.linalg.eigh(hessian)
    keep = values > EIGENVALUE_TOLERANCE
    covariance = 2.0 * (vectors[:, keep] / values[keep]) @ vectors[:, keep].T
    jacobian = []
    for i, block in enumerate(cp.blocks):
        weighted = fit.ZtViX[block] @ fit.C
        jacobian.append(s2 * 2.0 * theta[i] * weighted.T @ weighted)
    jacobian.append(2.0 * sigma * fit.C)
    return covariance, jacobian


def _tests(
    weights: np.ndarray,
    covariance_beta: np.ndarray,
    covariance_par: np.ndarray,
    jacobian: list[np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Per row of ``weights`` (contrasts over β): the SE and the Satterthwaite df."""
    variance = np.einsum("ij,jk,ik->i", weights, covariance_beta, weights)
    gradient = np.stack([np.einsum("ij,jk,ik->i", weights, J, weights) for J in jacobian], axis=1)
    denominator = np.einsum("ij,jk,ik->i", gradient, covariance_par, gradient)
    with np.errstate(divide="ignore", invalid="ignore"):
        df = 2.0 * variance**2 / denominator
    return np.sqrt(variance), df


def lmm_design(design: MixedDesign) -> LmmFit:
    """Fit the linear mixed model to a :class:`~analysis.mixed.MixedDesign` (see :func:`lmm`)."""
    cp = _crossproducts(design)
    if np.ptp(design.ratings) == 0:
        raise AnalysisError("the linear mixed model needs ratings that vary; all are equal")
    phi = _minimise(cp)
    fit = _reml(phi, cp)
    sigma = float(np.sqrt(fit.r2 / (cp.n - cp.p)))
    theta = np.sqrt(phi)
    covariance_beta = sigma**2 * fit.C
    covariance_par, jacobian = _satterthwaite(fit, cp, theta, sigma)
    se, df = _tests(np.eye(cp.p), covariance_beta, covariance_par, jacobian)
    t = fit.beta / se
    fixed = pd.DataFrame(
        {
            "term": ["(Intercept)", *TERMS],
            "estimate": fit.beta,
            "se": se,
            "df": df,
            "t": t,
            "p": 2.0 * stats.t.sf(np.abs(t), df),
        }
    )
    weights = np.column_stack([np.zeros(len(pair_weights())), pair_weights()])
    pair_se, pair_df = _tests(weights, covariance_beta, covariance_par, jacobian)
    return LmmFit(
        fixed=fixed.loc[:, list(LMM_FIXED_COLUMNS)],
        contrasts=contrast_frame(weights @ fit.beta, pair_se, pair_df),
        variances=Variances(
            participant=float(phi[0] * sigma**2),
            riddle=float(phi[1] * sigma**2),
            residual=sigma**2,
        ),
        reml_loglik=-fit.deviance / 2.0,
        theta=(float(theta[0]), float(theta[1])),
        singular=bool(np.min(theta) < SINGULAR_TOLERANCE),
        n_obs=design.n,
        n_participants=len(design.participants),
        n_riddles=len(design.riddles),
    )


def lmm(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
    stimulus: str = "riddle",
) -> LmmFit:
    """Linear mixed model of one item: ``dv ~ within + (1 | subject) + (1 | stimulus)``, REML.

    Parameters
    ----------
    data : pd.DataFrame
        Long format, one row per answer of one item (rows without a rating are dropped).
    dv, within, subject, stimulus : str
        Columns of the rating, the condition (values in ``CONDITIONS``, ``SS`` the reference),
        the participant id and the riddle id.

    Returns
    -------
    LmmFit
        As ``lmerTest::lmer(rating ~ condition + (1 | participant) + (1 | riddle))``.
    """
    return lmm_design(mixed_design(data, dv=dv, within=within, subject=subject, stimulus=stimulus))
