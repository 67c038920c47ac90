"""The cumulative link mixed model of one item, as ``ordinal::clmm`` fits it by default.

``ordered(rating) ~ condition + (1 | participant) + (1 | riddle)``: logit link, flexible
thresholds (one between each pair of adjacent observed ratings), the Laplace approximation
(:mod:`analysis.laplace`); a positive β means higher ratings.

The approximate −log L is minimised over (α, β, s² ≥ 0) with its exact gradient (L-BFGS-B from
clmm's start, then Newton steps on the free parameters). The variances rather than clmm's
standard deviations are the optimiser's variables because −log L is even in each s, so s = 0 is
always stationary in s and an optimiser that reaches it stays, while in s² it moves off when the
optimum is inside. The standard errors come from the inverse Hessian over the free parameters
computed as clmm computes it (ordinal's ``deriv12``: central differences, step 1e-4, of its own
evaluation with the inner tolerance 1e-4): an exact Hessian differs from clmm's by up to a few
1e-3 in the SEs. As in clmm, a standard deviation below 1e-3 is on its boundary and left out of
the Hessian; the fit is then reported as singular.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd
from scipy import optimize, special, stats

from analysis.laplace import LaplaceLikelihood, OrdinalData, ordinal_data
from analysis.mixed import (
    TERMS,
    MixedDesign,
    Variances,
    contrast_frame,
    mixed_design,
    pair_weights,
)

THRESHOLD_COLUMNS = ("threshold", "estimate", "se")
"""Columns of :attr:`ClmmFit.thresholds`: ``"1|2"`` etc. (adjacent observed ratings)."""

CLMM_FIXED_COLUMNS = ("term", "estimate", "se", "z", "p")
"""Columns of :attr:`ClmmFit.fixed`: the condition terms, as ``summary(clmm(...))``."""

BOUNDARY_SD = 1e-3
"""ordinal's ``paratBoundary2`` tolerance: a random-effect SD below it is on its boundary."""

ZERO_SD = 1e-5
"""Where the slope in s is taken to get the derivative in s² at s = 0."""

HessianSource = Literal["clmm", "exact", "none"]

CLMM_POLISH_LIMIT = 0.01
"""The largest step from the exact optimum to clmm's that is taken (they lie ~1e-3 apart)."""

RESTARTS = 5
"""At most this many runs of L-BFGS-B, each from where the last stopped."""

CLMM_HESSIAN_STEP = 1e-4
"""The step of ordinal's ``deriv12``, behind clmm's standard errors."""


@dataclass(frozen=True, slots=True)
class ClmmFit:
    """A fitted cumulative link mixed model of one item.

    Attributes
    ----------
    thresholds : pd.DataFrame
        The thresholds (:data:`THRESHOLD_COLUMNS`).
    fixed : pd.DataFrame
        The condition terms (:data:`CLMM_FIXED_COLUMNS`), latent logit scale.
    contrasts : pd.DataFrame
        Table 1's pairs (:data:`analysis.mixed.CONTRAST_COLUMNS`), z-tests.
    variances : Variances
        Variances of the participant and riddle intercepts (``VarCorr(fit)``, i.e. ``ST²``).
    loglik : float
        The Laplace log-likelihood (``logLik(fit)``).
    singular : bool
        Whether a random-effect SD is on its boundary (below :data:`BOUNDARY_SD`).
    max_gradient : float
        Largest absolute gradient of clmm's −log L at the estimate (its ``max.grad``).
    hessian : {"clmm", "exact", "none"}
        Whose Hessian gave the standard errors: clmm's own (as R), the exact one where clmm's
        is not positive definite (R then reports none), or none (all SEs NaN).
    n_obs, n_participants, n_riddles : int
        Rows and grouping levels used.
    """

    thresholds: pd.DataFrame
    fixed: pd.DataFrame
    contrasts: pd.DataFrame
    variances: Variances
    loglik: float
    singular: bool
    max_gradient: float
    hessian: HessianSource
    n_obs: int
    n_participants: int
    n_riddles: int

    @property
    def at_zero(self) -> tuple[str, ...]:
        """The random effects whose SD is on its boundary (what makes the fit singular)."""
        variances = {"participant": self.variances.participant, "riddle": self.variances.riddle}
        return tuple(g for g, v in variances.items() if np.sqrt(v) < BOUNDARY_SD)


def _start(data: OrdinalData) -> np.ndarray:
    """Thresholds at the logits of the cumulative shares, β = 0, s = 1 (as clmm's ST start)."""
    shares = np.cumsum(np.bincount(data.category, minlength=data.n_thresholds + 1))[:-1]
    alpha = special.logit(shares / len(data.category))
    return np.concatenate([alpha, np.zeros(data.X.shape[1]), np.ones(2)])


def _hessian(laplace: LaplaceLikelihood, params: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Central differences of the exact gradient over the free parameters, symmetrised."""
    index = np.flatnonzero(free)
    hessian = np.zeros((len(index), len(index)))
    for column, j in enumerate(index):
        delta = 1e-5 * max(1.0, abs(params[j]))
        up, down = params.copy(), params.copy()
        up[j] += delta
        down[j] -= delta
        hessian[:, column] = (laplace(up)[1][index] - laplace(down)[1][index]) / (2.0 * delta)
    return (hessian + hessian.T) / 2.0


def _clmm_derivatives(
    laplace: LaplaceLikelihood, params: np.ndarray, free: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """clmm's gradient and Hessian over the free parameters: ordinal's ``deriv12`` on its own
    evaluation (central differences with step 1e-4)."""
    index = np.flatnonzero(free)
    delta = CLMM_HESSIAN_STEP

    def value(offsets: dict[int, float]) -> float:
        x = params.copy()
        for j, offset in offsets.items():
            x[index[j]] += offset
        return laplace.clmm_value(x)

    centre = value({})
    gradient = np.zeros(len(index))
    hessian = np.zeros((len(index), len(index)))
    for j in range(len(index)):
        up, down = value({j: delta}), value({j: -delta})
        gradient[j] = (up - down) / (2.0 * delta)
        hessian[j, j] = (up - 2.0 * centre + down) / delta**2
        for i in range(j):
            corners = [
                value({i: a, j: b})
                for a, b in ((delta, delta), (delta, -delta), (-delta, delta), (-delta, -delta))
            ]
            hessian[i, j] = hessian[j, i] = (corners[0] - corners[1] - corners[2] + corners[3]) / (
                4.0 * delta**2
            )
    return gradient, hessian


def _towards_clmm(
    laplace: LaplaceLikelihood, params: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """From the exact optimum to clmm's: Newton steps on clmm's own evaluation.

    clmm minimises its evaluation (inner tolerance 1e-4), whose optimum lies up to ~1e-3 from
    the exact one where a random-effect variance is large; its reported estimates are that
    optimum's. Returns the estimate and clmm's gradient and Hessian there.
    """
    free = _free(params)
    gradient, hessian = _clmm_derivatives(laplace, params, free)
    value = laplace.clmm_value(params)
    for _ in range(3):
        try:
            np.linalg.cholesky(hessian)  # Newton only where the model is convex
            step = np.linalg.solve(hessian, gradient)
        except np.linalg.LinAlgError:
            break
        if np.max(np.abs(step)) > CLMM_POLISH_LIMIT or np.max(np.abs(gradient)) < 1e-8:
            break
        trial = params.copy()
        trial[free] -= step
        trial_value = laplace.clmm_value(trial)
        if not trial_value < value:
            break
        params, value = trial, trial_value
        gradient, hessian = _clmm_derivatives(laplace, params, free)
    return params, gradient, hessian


def _in_variances(
    laplace: LaplaceLikelihood, m: int
) -> Callable[[np.ndarray], tuple[float, np.ndarray]]:
    """−log L over (α, β, s²): s = 0 is stationary in s (−log L is even in s), not in s²."""

    def objective(params: np.ndarray) -> tuple[float, np.ndarray]:
        sd = np.sqrt(np.clip(params[m - 2 :], 0.0, None))
        value, gradient = laplace(np.concatenate([params[: m - 2], sd]))
        for j, s in enumerate(sd):
            where = m - 2 + j
            if s < ZERO_SD:  # d/d(s²) at 0 is half the curvature in s: from the slope at ZERO_SD
                probe = np.concatenate([params[: m - 2], sd])
                probe[where] = ZERO_SD
                gradient[where] = laplace(probe)[1][where] / (2.0 * ZERO_SD)
            else:
                gradient[where] /= 2.0 * s
        return value, gradient

    return objective


def _free(params: np.ndarray) -> np.ndarray:
    """Every parameter but a standard deviation on its boundary."""
    free = np.ones(len(params), dtype=bool)
    free[-2:] = params[-2:] >= BOUNDARY_SD
    return free


def _optimise(laplace: LaplaceLikelihood, start: np.ndarray) -> np.ndarray:
    """The estimate: L-BFGS-B over (α, β, s² ≥ 0), then Newton steps on the free parameters."""
    m = len(start)
    objective = _in_variances(laplace, m)
    x = np.concatenate([start[: m - 2], start[m - 2 :] ** 2])
    for _ in range(RESTARTS):
        result = optimize.minimize(
            objective,
            x,
            jac=True,
            method="L-BFGS-B",
            bounds=[(None, None)] * (m - 2) + [(0.0, None)] * 2,
            options={"ftol": 1e-15, "gtol": 1e-9, "maxiter": 1000, "maxcor": 20},
        )
        x = result.x
        # L-BFGS-B can stall on a line search far from the optimum: start its memory afresh
        projected = np.where((x > 0) | (np.arange(m) < m - 2) | (result.jac < 0), result.jac, 0.0)
        if np.max(np.abs(projected)) < 1e-7:
            break
    params = np.concatenate([x[: m - 2], np.sqrt(np.clip(x[m - 2 :], 0.0, None))])
    value, gradient = laplace(params)
    for _ in range(5):
        free = _free(params)
        if np.max(np.abs(gradient[free])) < 1e-10:
            break
        try:
            step = np.linalg.solve(_hessian(laplace, params, free), gradient[free])
        except np.linalg.LinAlgError:
            break
        trial = params.copy()
        trial[free] -= step
        trial[m - 2 :] = np.clip(trial[m - 2 :], 0.0, None)
        trial_value, trial_gradient = laplace(trial)
        if not trial_value <= value + 1e-12:
            break
        params, value, gradient = trial, trial_value, trial_gradient
    return params


def _threshold_names(levels: np.ndarray) -> list[str]:
    text = [f"{level:g}" for level in levels]
    return [f"{low}|{high}" for low, high in itertools.pairwise(text)]


def _covariance(
    laplace: LaplaceLikelihood, params: np.ndarray, clmm_hessian: np.ndarray
) -> tuple[np.ndarray, HessianSource]:
    """The covariance of the estimates (NaN for SDs on their boundary) and whose Hessian it is.

    clmm inverts its own Hessian by Cholesky and reports no standard errors when that fails
    ("Variance-covariance matrix of the parameters is not defined"); its finite differences of
    a loosely converged mode can make it indefinite where the exact one is not, so then the
    exact Hessian is used, and failing that the SEs are NaN.
    """
    m = len(params)
    free = _free(params)
    covariance = np.full((m, m), np.nan)
    candidates: tuple[tuple[HessianSource, Callable[[], np.ndarray]], ...] = (
        ("clmm", lambda: clmm_hessian),
        ("exact", lambda: _hessian(laplace, params, free)),
    )
    for source, hessian in candidates:
        try:
            factor = np.linalg.cholesky(hessian())
        except np.linalg.LinAlgError:
            continue
        inverse_factor = np.linalg.inv(factor)
        covariance[np.ix_(free, free)] = inverse_factor.T @ inverse_factor
        return covariance, source
    return covariance, "none"


def _fixed_frame(beta: np.ndarray, se: np.ndarray) -> pd.DataFrame:
    z = beta / se
    frame = pd.DataFrame(
        {
            "term": list(TERMS),
            "estimate": beta,
            "se": se,
            "z": z,
            "p": 2.0 * stats.norm.sf(np.abs(z)),
        }
    )
    return frame.loc[:, list(CLMM_FIXED_COLUMNS)]


def clmm_design(design: MixedDesign) -> ClmmFit:
    """Fit the cumulative link mixed model to a :class:`~analysis.mixed.MixedDesign`."""
    data, levels = ordinal_data(design)
    laplace = LaplaceLikelihood(data)
    params, gradient, clmm_hessian = _towards_clmm(laplace, _optimise(laplace, _start(data)))
    covariance, hessian = _covariance(laplace, params, clmm_hessian)
    se = np.sqrt(np.diag(covariance))
    k, m = data.n_thresholds, data.n_parameters
    terms = slice(k, m - 2)
    weights = pair_weights()
    pair_variance = np.einsum("ij,jk,ik->i", weights, covariance[terms, terms], weights)
    sd = params[m - 2 :]
    thresholds = pd.DataFrame(
        {"threshold": _threshold_names(levels), "estimate": params[:k], "se": se[:k]}
    )
    return ClmmFit(
        thresholds=thresholds.loc[:, list(THRESHOLD_COLUMNS)],
        fixed=_fixed_frame(params[terms], se[terms]),
        contrasts=contrast_frame(weights @ params[terms], np.sqrt(pair_variance)),
        variances=Variances(participant=float(sd[0] ** 2), riddle=float(sd[1] ** 2)),
        # as clmm reports it: its own evaluation at the estimate (within ~1e-5 of the exact)
        loglik=-laplace.clmm_value(params),
        singular=bool(np.min(sd) < BOUNDARY_SD),
        max_gradient=float(np.max(np.abs(gradient))),
        hessian=hessian,
        n_obs=design.n,
        n_participants=len(design.participants),
        n_riddles=len(design.riddles),
    )


def clmm(
    data: pd.DataFrame,
    *,
    dv: str = "rating",
    within: str = "condition",
    subject: str = "participant",
    stimulus: str = "riddle",
) -> ClmmFit:
    """Cumulative link mixed model of one item: ``ordered(dv) ~ within + (1 | subject) +
    (1 | stimulus)``.

    Parameters
    ----------
    data : pd.DataFrame
        Long format, one row per answer of one item (rows without a rating are dropped).
    dv, within, subject, stimulus : str
        Columns of the rating, the condition (``SS`` the reference), the participant id and
        the riddle id.

    Returns
    -------
    ClmmFit
        As ``ordinal::clmm(ordered(rating) ~ condition + (1 | participant) + (1 | riddle))``.
    """
    return clmm_design(mixed_design(data, dv=dv, within=within, subject=subject, stimulus=stimulus))
