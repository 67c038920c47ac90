"""The Laplace approximation of the cumulative link mixed model's likelihood, with its gradient.

The model of :mod:`analysis.ordinal_mixed`: with b = diag(s) u, u ~ N(0, I),

    P(rating ≤ j) = F(α_j − η),   η = x'β + z' diag(s) u,   F the logistic distribution.

For parameters (α, β, s) the conditional mode û minimises h(u) = −Σ log π_i(u) + ½ u'u
(Newton with step halving, as ordinal's ``update.u``) and

    −log L ≈ h(û) + ½ log|H(û)|,   H = Z̃' W Z̃ + I,   W = −∂² log π / ∂η².

:class:`LaplaceLikelihood` evaluates it with its exact gradient — the explicit derivatives at û,
plus the change of ½ log|H| through W (third derivatives of log π) and through û (implicit
differentiation, dû = −H⁻¹ ∂²h/∂u∂θ) — and, separately, the way clmm itself evaluates it (for
its standard errors). H has the crossed form of :class:`analysis.mixed.CrossedSystem`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import special

from analysis.errors import AnalysisError
from analysis.mixed import CrossedSystem, MixedDesign, crossed_system

INNER_TOLERANCE = 1e-10
"""Largest gradient of h(u) at the conditional mode for the estimates (clmm stops at 1e-4)."""

CLMM_INNER_TOLERANCE = 1e-4
CLMM_INNER_ITERATIONS = 50
"""clmm's inner ``gradTol`` and its ``maxIter`` (also the limit of step halvings)."""


@dataclass(frozen=True, slots=True)
class OrdinalData:
    """The data as the Laplace approximation sees it."""

    category: np.ndarray  # (n,) 0 … J−1, index among the observed ratings
    X: np.ndarray  # (n, 3) condition dummies
    E: np.ndarray  # (n, q) one-hot participants then riddles
    participant: np.ndarray  # (n,) column of E
    riddle: np.ndarray  # (n,) column of E (offset by the participants)
    upper: np.ndarray  # (n, J − 1) 1 where α_j is the row's upper threshold
    lower: np.ndarray  # (n, J − 1) 1 where α_j is the row's lower threshold
    n_participants: int

    @property
    def n_thresholds(self) -> int:
        return int(self.upper.shape[1])

    @property
    def n_parameters(self) -> int:
        return self.n_thresholds + self.X.shape[1] + 2


@dataclass(frozen=True, slots=True)
class RowTerms:
    """Per row: log π and its derivatives in a = α_c − η and b = α_{c−1} − η, at one u."""

    log_pi: np.ndarray
    d_eta: np.ndarray  # ∂ log π / ∂η
    W: np.ndarray  # −∂² log π / ∂η²
    la: np.ndarray
    lb: np.ndarray
    d_eta_a: np.ndarray  # ∂(∂ log π/∂η)/∂a
    d_eta_b: np.ndarray
    W_a: np.ndarray  # ∂W/∂a
    W_b: np.ndarray


def ordinal_data(design: MixedDesign) -> tuple[OrdinalData, np.ndarray]:
    levels, category = np.unique(design.ratings, return_inverse=True)
    if len(levels) < 2:
        raise AnalysisError(
            f"the cumulative link mixed model needs at least 2 different ratings, got "
            f"{len(levels)} ({levels[0]:g})"
        )
    J = len(levels)
    n = design.n
    upper = np.zeros((n, J - 1))
    lower = np.zeros((n, J - 1))
    rows = np.arange(n)
    upper[rows[category < J - 1], category[category < J - 1]] = 1.0
    lower[rows[category > 0], category[category > 0] - 1] = 1.0
    by_participant, by_riddle = design.groups()
    data = OrdinalData(
        category=category,
        X=design.fixed_matrix(intercept=False),
        E=np.column_stack([by_participant, by_riddle]),
        participant=design.participant,
        riddle=design.riddle + len(design.participants),
        upper=upper,
        lower=lower,
        n_participants=len(design.participants),
    )
    return data, levels


def logistic(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """F, its density f and the density's first two derivatives (0 at ±∞)."""
    F = special.expit(x)
    G = special.expit(-x)
    f = F * G
    return F, f, f * (G - F), f * (1.0 - 6.0 * f)


def row_terms(a: np.ndarray, b: np.ndarray) -> RowTerms:
    Fa, fa, f1a, f2a = logistic(a)
    _, fb, f1b, f2b = logistic(b)
    pi = Fa * special.expit(-b) * -np.expm1(b - a)  # F(a) − F(b) without cancellation
    la, lb = fa / pi, -fb / pi
    laa, lbb, lab = f1a / pi - la**2, -f1b / pi - lb**2, -la * lb
    laaa = f2a / pi - f1a * la / pi - 2.0 * la * laa
    laab = -f1a * lb / pi - 2.0 * la * lab
    labb = -lab * lb - la * lbb
    lbbb = -f2b / pi + f1b * lb / pi - 2.0 * lb * lbb
    return RowTerms(
        log_pi=np.log(pi),
        d_eta=-(la + lb),
        W=-(laa + 2.0 * lab + lbb),
        la=la,
        lb=lb,
        d_eta_a=-(laa + lab),
        d_eta_b=-(lab + lbb),
        W_a=-(laaa + 2.0 * laab + labb),
        W_b=-(laab + 2.0 * labb + lbbb),
    )


def second_order(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """log π, ∂ log π/∂η and W per row: what the Newton steps for û need (see row_terms)."""
    Fa = special.expit(a)
    fa, fb = Fa * special.expit(-a), special.expit(b) * special.expit(-b)
    pi = Fa * special.expit(-b) * -np.expm1(b - a)
    la, lb = fa / pi, -fb / pi
    curvature = (fa * (1.0 - 2.0 * Fa) - fb * (1.0 - 2.0 * special.expit(b))) / pi
    return np.log(pi), -(la + lb), (la + lb) ** 2 - curvature


def split_parameters(
    params: np.ndarray, data: OrdinalData
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    k = data.n_thresholds
    return params[:k], params[k : k + data.X.shape[1]], params[k + data.X.shape[1] :]


class LaplaceLikelihood:
    """−log L of the Laplace approximation and its gradient; remembers the last mode as start."""

    def __init__(self, data: OrdinalData) -> None:
        self.data = data
        self.u = np.zeros(data.E.shape[1])
        self.q_participants = data.n_participants

    def _scales(self, s: np.ndarray) -> np.ndarray:
        return np.repeat(s, [self.q_participants, self.data.E.shape[1] - self.q_participants])

    def _limits(self, params: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """a = α_c − η and b = α_{c−1} − η of every row (±∞ beyond the outer categories)."""
        alpha, beta, s = split_parameters(params, self.data)
        eta = self.data.X @ beta + self.data.E @ (self._scales(s) * u)
        bounded = np.concatenate([[-np.inf], alpha, [np.inf]])
        return bounded[self.data.category + 1] - eta, bounded[self.data.category] - eta

    def _h(self, params: np.ndarray, u: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """h(u), ∂ log π/∂η and W; h is ∞ where a probability is not positive (disordered α)."""
        with np.errstate(all="ignore"):  # ±∞ limits and disordered α become h = ∞
            log_pi, d_eta, W = second_order(*self._limits(params, u))
            h = float(-np.sum(log_pi) + 0.5 * u @ u)
        return (h if np.isfinite(h) else np.inf), d_eta, W

    def _system(self, W: np.ndarray, s: np.ndarray) -> CrossedSystem:
        """H = Z̃' W Z̃ + I, factorised."""
        P = self.q_participants
        R = self.data.E.shape[1] - P
        p, r = self.data.participant, self.data.riddle - P
        first = 1.0 + s[0] ** 2 * np.bincount(p, W, minlength=P)
        second = 1.0 + s[1] ** 2 * np.bincount(r, W, minlength=R)
        cross = s[0] * s[1] * np.bincount(p * R + r, W, minlength=P * R).reshape(P, R)
        return crossed_system(first, second, cross)

    def _newton(
        self, params: np.ndarray, u: np.ndarray, *, tolerance: float, slack: float
    ) -> tuple[np.ndarray, float, CrossedSystem]:
        """Newton steps on h from ``u`` until max|∂h/∂u| < ``tolerance``, as ordinal's
        ``update.u``: a step is halved while h rises (by more than ``slack``·|h|), and the step
        factor doubles back towards 1 after each step. Returns û, h(û) and H(û)."""
        s = split_parameters(params, self.data)[2]
        scales = self._scales(s)
        h, d_eta, W = self._h(params, u)
        if not np.isfinite(h):
            return u, h, self._system(np.zeros_like(W), s)
        factor = 1.0
        for _ in range(CLMM_INNER_ITERATIONS):
            system = self._system(W, s)
            gradient = scales * (self.data.E.T @ -d_eta) + u
            if np.max(np.abs(gradient)) < tolerance:
                return u, h, system
            step = system.solve(gradient)
            trial = u - factor * step
            trial_h, trial_d_eta, trial_W = self._h(params, trial)
            for _ in range(CLMM_INNER_ITERATIONS):
                if trial_h <= h + slack * abs(h):
                    break
                factor /= 2.0
                trial = u - factor * step
                trial_h, trial_d_eta, trial_W = self._h(params, trial)
            else:
                return u, h, system  # no step lowers h: as converged as rounding allows
            u, h, d_eta, W = trial, trial_h, trial_d_eta, trial_W
            factor = min(1.0, 2.0 * factor)
        return u, h, self._system(W, s)

    def mode(self, params: np.ndarray) -> tuple[np.ndarray, float, CrossedSystem]:
        """û to :data:`INNER_TOLERANCE` (from the last mode), h(û) and H(û)."""
        u, h, system = self._newton(params, self.u, tolerance=INNER_TOLERANCE, slack=1e-13)
        if not np.isfinite(h) and np.any(self.u):
            u, h, system = self._newton(
                params, np.zeros_like(self.u), tolerance=INNER_TOLERANCE, slack=1e-13
            )
        if np.isfinite(h):
            self.u = u
        return u, h, system

    def clmm_value(self, params: np.ndarray) -> float:
        """−log L as clmm evaluates it: Newton from u = 0 until max|∂h/∂u| < 1e-4.

        clmm's standard errors are central differences of this function; its loose inner
        tolerance moves them by up to a few 1e-3 from those of the exact approximation.
        """
        start = np.zeros(self.data.E.shape[1])
        try:
            _, h, system = self._newton(params, start, tolerance=CLMM_INNER_TOLERANCE, slack=0.0)
        except np.linalg.LinAlgError:
            return np.inf
        return h + 0.5 * system.log_det if np.isfinite(h) else np.inf

    def __call__(self, params: np.ndarray) -> tuple[float, np.ndarray]:
        """−log L and its gradient in (α, β, s)."""
        try:
            u, h, system = self.mode(params)
        except np.linalg.LinAlgError:
            return np.inf, np.zeros_like(params)
        if not np.isfinite(h):
            return np.inf, np.zeros_like(params)
        with np.errstate(all="ignore"):  # ±∞ limits and disordered α become h = ∞
            terms = row_terms(*self._limits(params, u))
        return h + 0.5 * system.log_det, self._gradient(params, u, terms, system.inverse())

    def _gradient(
        self, params: np.ndarray, u: np.ndarray, pieces: RowTerms, H_inverse: np.ndarray
    ) -> np.ndarray:
        data = self.data
        s = split_parameters(params, data)[2]
        k, m = data.n_thresholds, data.n_parameters
        P = self.q_participants
        n = len(data.category)
        Z = data.E * self._scales(s)[None, :]
        eta_u = np.column_stack([np.zeros((n, k)), data.X, u[data.participant], u[data.riddle]])
        thresholds_a = np.column_stack([data.upper, np.zeros((n, m - k))])
        thresholds_b = np.column_stack([data.lower, np.zeros((n, m - k))])
        da, db = thresholds_a - eta_u, thresholds_b - eta_u
        explicit = -(pieces.la @ da + pieces.lb @ db)
        d_deta = pieces.d_eta_a[:, None] * da + pieces.d_eta_b[:, None] * db
        cross = -Z.T @ d_deta
        cross[:P, m - 2] += data.E[:, :P].T @ -pieces.d_eta
        cross[P:, m - 1] += data.E[:, P:].T @ -pieces.d_eta
        eta_total = eta_u + Z @ (-H_inverse @ cross)
        dW = pieces.W_a[:, None] * (thresholds_a - eta_total)
        dW += pieces.W_b[:, None] * (thresholds_b - eta_total)
        ZH = Z @ H_inverse
        leverage = np.sum(ZH * Z, axis=1)
        gradient = explicit + 0.5 * leverage @ dW
        rows = np.arange(n)
        gradient[m - 2] += pieces.W @ ZH[rows, data.participant]
        gradient[m - 1] += pieces.W @ ZH[rows, data.riddle]
        return gradient
