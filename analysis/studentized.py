"""The studentized range distribution's survival function by fixed Gauss–Legendre quadrature.

Q = W / S, with W the range of ``k`` independent standard normals and S² an independent
χ²_ν / ν, so

    P(Q > q) = ∫ f_S(s) P(W > q s) ds,
    P(W > w) = k ∫ φ(u) (Φ(u)^(k−1) − [Φ(u) − Φ(u − w)]^(k−1)) du,

the inner form keeping the small tail probabilities of large ``w`` free of cancellation. The
outer integral runs over x = log s, where the density of S is ∝ exp(ν (x − (e^(2x) − 1) / 2)):
smooth and unimodal at x = 0 for every ν; its range is cut where that density has fallen by
e^−45 and covered by :data:`OUTER_NODES` Gauss–Legendre nodes, the inner one by
:data:`INNER_NODES` nodes over u ∈ [−9, 9] (φ is below 1e-17 beyond). All the q of one ν are
one vectorised evaluation, a few milliseconds, where scipy's ``studentized_range.sf`` (adaptive
double quadrature) takes tens of milliseconds per value with many degrees of freedom. The two
agree within 1e-10 up to :data:`LARGE_DF` degrees of freedom
(``tests/analysis/test_studentized.py``, which also checks R's ``ptukey``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import optimize, special

from analysis.errors import AnalysisError

OUTER_NODES = 160
INNER_NODES = 120
LARGE_DF = 25_000.0
"""Above this many degrees of freedom S is taken as 1 (P(Q > q) = P(W > q)), as R's ``ptukey``
does (its ``dlarg``); the difference is below 3e-5 (k = 4)."""
_DROP = 45.0
"""How far (in log density) the outer range reaches below the density's peak."""


@lru_cache(maxsize=4)
def _legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(n)


@lru_cache(maxsize=64)
def _outer(df: float) -> tuple[np.ndarray, np.ndarray]:
    """Nodes s and weights (density × dx) of the integral over S for ``df`` degrees of freedom."""

    def drop(x: float) -> float:
        return df * (x - np.expm1(2.0 * x) / 2.0) + _DROP

    low = optimize.brentq(drop, -_DROP / df - 50.0, 0.0)
    high = optimize.brentq(drop, 0.0, 0.5 * np.log1p(2.0 * _DROP / df) + 1.0)
    nodes, weights = _legendre(OUTER_NODES)
    x = 0.5 * (high - low) * nodes + 0.5 * (high + low)
    half = df / 2.0
    log_density = (
        half * np.log(half) - special.gammaln(half) + np.log(2.0) + df * x - half * np.exp(2.0 * x)
    )
    return np.exp(x), 0.5 * (high - low) * weights * np.exp(log_density)


@lru_cache(maxsize=1)
def _inner() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes u over [−9, 9] (φ(u) < 1e-17 beyond), weights × φ(u), and Φ(u)."""
    nodes, weights = _legendre(INNER_NODES)
    u = 9.0 * nodes
    density = np.exp(-0.5 * u**2) / np.sqrt(2.0 * np.pi)
    return u, 9.0 * weights * density, special.ndtr(u)


def _range_sf(w: np.ndarray, k: int) -> np.ndarray:
    """P(W > w) for the range of ``k`` standard normals, elementwise over ``w`` ≥ 0."""
    u, weights, top = _inner()
    inside = top - special.ndtr(u - w[..., np.newaxis])
    sf = k * ((top ** (k - 1) - inside ** (k - 1)) @ weights)
    return np.clip(sf, 0.0, 1.0)


def studentized_range_sf(q: np.ndarray | float, k: int, df: float) -> np.ndarray:
    """P(Q > q) of the studentized range of ``k`` means with ``df`` degrees of freedom.

    ``q`` may be any shape; q ≤ 0 gives 1, q = ∞ gives 0, NaN stays NaN.
    """
    if not df > 0 or not np.isfinite(df) or k < 2:
        raise AnalysisError(f"studentized range needs finite df > 0 and k >= 2, got {df}, {k}")
    q = np.asarray(q, dtype=float)
    flat = q.ravel()
    result = np.where(flat > 0, 0.0, 1.0)
    result[np.isnan(flat)] = np.nan
    finite = np.isfinite(flat) & (flat > 0)
    if finite.any() and df > LARGE_DF:
        result[finite] = _range_sf(flat[finite], k)
    elif finite.any():
        s, weights = _outer(float(df))
        w = flat[finite, np.newaxis] * s[np.newaxis, :]
        result[finite] = np.clip(_range_sf(w, k) @ weights, 0.0, 1.0)
    return result.reshape(q.shape)
