"""Lip and jaw motion: contextual Gaussian models per pseudo-phoneme (the paper's section 4.1).

Public API
----------
context_features
    The prosodic context θ_t (energy level, voicing, log-F0, ...) at given times.
CGMStatistics
    Per-phoneme sufficient statistics (Σ y Ωᵀ, Σ Ω Ωᵀ, Σ y yᵀ, counts); they add and merge.
fit_cgm
    Statistics → a fitted :class:`LipJawModel` (eq. 3 with ridge and back-off to pooled models).
LipJawModel
    ``fit(episodes)`` and ``predict(request, fps=..., smoother=...)``: "articulatory" (the
    default), "boundary" or "mlpg".
mlpg
    Maximum-likelihood trajectory generation with static and velocity features (banded solve).
CONTEXT_KINDS, DEFAULT_CONTEXT
    The candidate contexts and the chosen one (``docs/lip-jaw-model.md``).
"""

from synthesis.lipjaw.context import CONTEXT_KINDS, DEFAULT_CONTEXT, context_features
from synthesis.lipjaw.model import LipJawModel, fit_cgm
from synthesis.lipjaw.smoothing import mlpg
from synthesis.lipjaw.statistics import CGMStatistics

__all__ = [
    "CONTEXT_KINDS",
    "DEFAULT_CONTEXT",
    "CGMStatistics",
    "LipJawModel",
    "context_features",
    "fit_cgm",
    "mlpg",
]
