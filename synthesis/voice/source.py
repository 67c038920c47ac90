"""Sound sources of the laughter voice: glottal pulses, breath noise and transients.

The glottal source is computed from the running phase of the per-sample F0 (phase accumulation),
so any contour, however fast it moves, is followed cycle by cycle without resampling. The pulse
is the derivative of an asymmetric raised-cosine glottal flow (Rosenberg 1971 with a smooth
closure): it carries the lip-radiation tilt, has no discontinuity (hence little aliasing), and
its sharpness of closure sets the brightness.
"""

from __future__ import annotations

import math

import numpy as np

OPEN_QUOTIENT = 0.62
"""Fraction of each glottal cycle the folds are open: laughter is breathy, so above modal 0.5."""

MIN_FALL_SAMPLES = 4.0
"""Shortest glottal closing phase, in samples: sharper closures would alias at low rates."""

JITTER_STEP_SECONDS = 0.002
"""Time between independent F0 perturbations (about one cycle at laughter's F0)."""


def glottal_source(
    f0: np.ndarray,
    *,
    sample_rate: float,
    closing: np.ndarray,
    jitter: np.ndarray,
    shimmer: np.ndarray,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Glottal flow derivative and flow for a per-sample F0 contour.

    Parameters
    ----------
    f0 : np.ndarray [shape=(n,)]
        Fundamental frequency per sample, Hz (> 0 everywhere: gate unvoiced parts afterwards).
    sample_rate : float
    closing : np.ndarray [shape=(n,)]
        Fraction of the open phase spent closing (0 < closing < 1).
    jitter, shimmer : np.ndarray [shape=(n,)]
        Relative standard deviations of F0 and of cycle amplitude.
    rng : np.random.Generator

    Returns
    -------
    pulses : np.ndarray [shape=(n,)]
        The flow derivative, unit RMS per cycle.
    flow : np.ndarray [shape=(n,)]
        The glottal flow in [0, 1], used to pulse the breath noise with the cycles.
    """
    n = f0.size
    step = max(1, round(JITTER_STEP_SECONDS * sample_rate))
    coarse = rng.standard_normal(n // step + 2)
    wobble = np.interp(np.arange(n) / step, np.arange(coarse.size), coarse)
    cycles = np.cumsum(f0 * np.exp(jitter * wobble)) / sample_rate
    phase = cycles - np.floor(cycles)
    # A closing phase of under a few samples cannot be represented: it would alias.
    closing = np.clip(closing, MIN_FALL_SAMPLES * f0 / (OPEN_QUOTIENT * sample_rate), 0.5)
    rise = OPEN_QUOTIENT * (1.0 - closing)
    fall = OPEN_QUOTIENT * closing
    opening = phase < rise
    closing_now = ~opening & (phase < OPEN_QUOTIENT)
    fall_phase = np.where(closing_now, (phase - rise) / fall, 0.0)
    pulses = np.where(opening, math.pi / (2 * rise) * np.sin(math.pi * phase / rise), 0.0)
    pulses -= np.where(closing_now, math.pi / (2 * fall) * np.sin(math.pi * fall_phase), 0.0)
    flow = np.where(opening, 0.5 * (1 - np.cos(math.pi * phase / rise)), 0.0)
    flow += np.where(closing_now, 0.5 * (1 + np.cos(math.pi * fall_phase)), 0.0)
    # ∫ pulse² over a cycle is π²/8 (1/rise + 1/fall): divide it out so voice quality
    # changes the timbre, not the level.
    pulses /= np.sqrt(math.pi**2 / 8 * (1 / rise + 1 / fall))
    cycle_index = cycles.astype(np.int64)
    gains = 1.0 + rng.standard_normal(int(cycle_index[-1]) + 1 if n else 0)[cycle_index] * shimmer
    return pulses * np.clip(gains, 0.2, 2.0), flow


def burst(
    kind: str, *, length: int, sample_rate: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """A transient within a segment of ``length`` samples: a click or a plosive release.

    Returns
    -------
    samples : np.ndarray [shape=(length,)]
        The excitation (before the vocal-tract filter).
    active : np.ndarray [shape=(length,)]
        Where the transient sounds (1) or not (0), for the loudness stage.
    """
    samples = np.zeros(length)
    active = np.zeros(length)
    if kind == "click":
        # A tongue click: a few milliseconds of damped noise, not an impulse.
        start, attack, decay, span = int(0.3 * length), 0.0008, 0.003, 0.012
    else:
        # Closure, then a soft release that runs into a little aspiration.
        start, attack, decay, span = int(0.6 * length), 0.002, 0.012, 0.05
    stop = min(length, start + max(1, round(span * sample_rate)))
    t = np.arange(stop - start) / sample_rate
    envelope = np.sin(0.5 * np.pi * np.clip(t / attack, 0.0, 1.0)) ** 2 * np.exp(-t / decay)
    samples[start:stop] = rng.standard_normal(stop - start) * envelope
    active[start:stop] = 1.0
    return samples, active
