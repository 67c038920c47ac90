"""The costs of the paper's eqs. 4–8 for a sequence of motion segments."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.headbrow.library import SegmentLibrary


def duration_cost(d: np.ndarray | float, d_prime: np.ndarray | float) -> np.ndarray:
    """Eq. 7: ``C_dur(d, d') = e^{|d − d'|} − 1`` (seconds in, broadcasting).

    ``expm1`` is the same function, accurate for the small differences that matter most.
    """
    return np.expm1(np.abs(np.asarray(d, dtype=np.float64) - np.asarray(d_prime, np.float64)))


def continuity_cost(last: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Eq. 8: ``C_cont(s, s') = ‖last(s) − first(s')‖²`` in normalised units.

    Parameters
    ----------
    last, first : np.ndarray [shape=(..., 11)]
        Normalised last position of ``s`` and first position of ``s'`` (broadcasting).

    Returns
    -------
    np.ndarray [shape=(...)]
    """
    difference = np.asarray(last, dtype=np.float64) - np.asarray(first, dtype=np.float64)
    return np.einsum("...c,...c->...", difference, difference)


def check_gamma(gamma: float) -> float:
    """``gamma`` as a float in [0, 1], or SynthesisError quoting it."""
    value = float(gamma)
    if not (0.0 <= value <= 1.0):
        raise SynthesisError(f"gamma={gamma!r} must be in [0, 1]")
    return value


def sequence_costs(
    library: SegmentLibrary,
    indices: Sequence[int] | np.ndarray,
    durations: Sequence[float] | np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """The elementary costs of a segment sequence for phonemes of ``durations`` (s).

    Returns
    -------
    duration_costs : np.ndarray [shape=(K,)]
        ``C_dur(d(s_u), d(p_u))`` for u = 1..K (eq. 7).
    continuity_costs : np.ndarray [shape=(K − 1,)]
        ``C_cont(s_{u−1}, s_u)`` for u = 2..K (eq. 8).
    """
    chosen = np.asarray(indices, dtype=np.int64)
    wanted = np.asarray(durations, dtype=np.float64)
    if chosen.shape != wanted.shape or chosen.ndim != 1:
        raise SynthesisError(f"{chosen.size} segments for {wanted.size} phonemes")
    dur = duration_cost(library.durations[chosen], wanted)
    cont = continuity_cost(
        library.last_normalized[chosen[:-1]], library.first_normalized[chosen[1:]]
    )
    return dur, cont


def total_cost(duration_costs: np.ndarray, continuity_costs: np.ndarray, gamma: float) -> float:
    """Eq. 4: ``γ Σ_u C_dur + (1 − γ) Σ_{u≥2} C_cont`` (eqs. 5 and 6)."""
    return float(gamma * np.sum(duration_costs) + (1.0 - gamma) * np.sum(continuity_costs))
