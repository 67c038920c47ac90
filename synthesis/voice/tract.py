"""The vocal-tract stage of the laughter voice: formant filters that glide, open with the jaw.

Each call is an exhalation pulse with the mouth opening and closing on it: the jaw drops with
the call's energy (as the agent's own jaw does, :mod:`synthesis.lipjaw`) and F1 rises with it.
The voiced source is therefore filtered twice, by the tract with the jaw nearly closed and with
it wide open, and the two are mixed by the call's own energy envelope, so F1 sweeps up into
each call's peak and back down at its end; what a listener hears as a pulsing "ha", not a held
vowel. The formants of a laughing voice are also wider than in speech: the glottis of a breathy
call never closes fully, and its losses damp the tract (above all F1).
"""

from __future__ import annotations

from typing import Final

import numpy as np
from scipy import ndimage, signal

from synthesis.voice.articulation import (
    ASPIRATION_DAMPING,
    Articulation,
    articulation_sos,
    turbulence_sos,
)

GLIDE_SECONDS: Final = 0.02
"""Time over which formants move from one class to the next (coarticulation)."""
RUN_GAP_SECONDS: Final = 0.05
"""Silence after which a filter restarts from rest: the narrowest formant (80 Hz wide) has
decayed by over 100 dB by then."""
RUN_BLOCK: Final = 64
"""Block size (samples) on which :func:`filter_runs` finds the runs of sound."""
BREATHY_DAMPING: Final = 1.5
"""Bandwidth factor of the tract for voiced calls: the glottal losses of a breathy voice widen
the formants (Hanson 1997), and narrow modal resonances ring like a sung or spoken vowel
(a pitch tracker then locks onto F1 at the end of a call)."""
JAW_SWING: Final = 0.35
"""Relative change of the mouth opening over a call at intensity 1: F1 is ``1 - swing`` times
its value for the laugh's opening at the call's edges and ``1 + swing`` times at its energy
peak. A titter hardly opens the mouth: at intensity 0 the swing is half this."""


def jaw_swing(intensity: float) -> float:
    """The relative swing of the mouth opening over a call at ``intensity`` (0..1)."""
    return JAW_SWING * (0.5 + 0.5 * intensity)


def jaw_opening(
    energy: np.ndarray, segment: np.ndarray, starts: np.ndarray, calls: np.ndarray
) -> np.ndarray:
    """How far the jaw is open at each sample, 0..1: each call's energy over its peak.

    Parameters
    ----------
    energy : np.ndarray [shape=(n,)]
        The requested energy per sample.
    segment : np.ndarray [shape=(n,)]
        The segment of each sample.
    starts : np.ndarray [shape=(K + 1,)]
        Sample index of each segment boundary.
    calls : np.ndarray [shape=(K,)] bool
        Which segments are voiced calls (the jaw rests closed elsewhere).

    Returns
    -------
    jaw : np.ndarray [shape=(n,)]
    """
    if energy.size == 0:
        return np.zeros(0)
    lengths = np.diff(starts)
    nonempty = lengths > 0
    peaks = np.zeros(lengths.size)
    peaks[nonempty] = np.maximum.reduceat(energy, starts[:-1][nonempty])
    scale = np.where(calls & (peaks > 0), 1.0 / np.where(peaks > 0, peaks, 1.0), 0.0)
    return np.clip(energy * scale[segment], 0.0, 1.0)


def vocal_tract(
    voiced: np.ndarray,
    noise: np.ndarray,
    jaw: np.ndarray,
    *,
    filters: tuple[str, ...],
    segment: np.ndarray,
    tracts: dict[str, tuple[Articulation, Articulation, Articulation]],
    sample_rate: float,
) -> np.ndarray:
    """Filter both sources, gliding between the segments' filters.

    Voiced pulses go through the tract closed and open, mixed by ``jaw``. Noise goes through a
    damped copy of a vowel's tract at the laugh's mean opening: with the glottis open
    (aspiration, whisper) the formants widen, and noise through narrow resonances would ring
    periodically enough for a pitch tracker to call it voiced.

    Parameters
    ----------
    voiced, noise, jaw : np.ndarray [shape=(n,)]
    filters : tuple of str [shape=(K,)]
        The filter name of each segment.
    segment : np.ndarray [shape=(n,)]
        The segment of each sample.
    tracts : dict
        Filter name → (closed, mean, open) articulations.
    sample_rate : float
    """
    output = np.zeros_like(voiced)
    # Integer codes, not strings: comparing a string per sample is slow at 44.1 kHz.
    used = sorted(set(filters))
    codes = np.array([used.index(name) for name in filters])[segment]
    gap = round(RUN_GAP_SECONDS * sample_rate)
    for code, name in enumerate(used):
        weight = smooth((codes == code).astype(np.float64), GLIDE_SECONDS, sample_rate)
        closed, mean, opened = tracts.get(name, tracts["vowel"])
        if mean.voiced:
            source = voiced * weight
            # Closed-mouth classes (nasal murmurs, grunts) have one tract: no second pass.
            shares = ((mean, 1.0),) if closed == opened else ((closed, 1.0 - jaw), (opened, jaw))
            for articulation, share in shares:
                sos = articulation_sos(articulation, sample_rate, damping=BREATHY_DAMPING)
                filter_runs(output, source * share, sos, gap=gap)
        damping = ASPIRATION_DAMPING if mean.voiced else 1.0
        sos = articulation_sos(mean, sample_rate, damping=damping)
        filter_runs(output, noise * weight, sos, gap=gap)
        if mean.turbulence > 0 and not mean.voiced:
            turbulent = noise * (weight * mean.turbulence)
            filter_runs(output, turbulent, turbulence_sos(sample_rate), gap=gap)
    return output


def filter_runs(output: np.ndarray, source: np.ndarray, sos: np.ndarray, *, gap: int) -> None:
    """Add ``source`` filtered by ``sos`` to ``output`` in place, one run of sound at a time.

    Filtering long stretches of zeros lets the filter state decay into subnormal numbers,
    which slows IIR filtering tenfold. Runs are split at silent gaps of ``gap`` samples
    (:data:`RUN_GAP_SECONDS`), after which the ringing is below -100 dB: each run starts
    from rest. Runs are found on blocks of :data:`RUN_BLOCK` samples (a run may start up to a
    block early on zeros, which changes nothing), a fraction of the cost of indexing every
    sample.
    """
    n = source.size
    if n == 0:
        return
    blocks = -(-n // RUN_BLOCK)
    padded = np.zeros(blocks * RUN_BLOCK, dtype=bool)
    padded[:n] = source != 0
    sounding = np.flatnonzero(padded.reshape(blocks, RUN_BLOCK).any(axis=1))
    if sounding.size == 0:
        return
    breaks = np.flatnonzero(np.diff(sounding) > max(1, gap // RUN_BLOCK))
    starts = sounding[np.concatenate([[0], breaks + 1])] * RUN_BLOCK
    stops = (sounding[np.concatenate([breaks, [sounding.size - 1]])] + 1) * RUN_BLOCK
    for start, stop in zip(starts, stops, strict=True):
        end = min(n, int(stop) + gap)
        output[start:end] += signal.sosfilt(sos, source[start:end])


def smooth(values: np.ndarray, seconds: float, sample_rate: float) -> np.ndarray:
    """A triangular moving average spanning ``seconds`` of a piecewise-constant signal.

    Only the neighbourhoods of the steps are filtered (two box filters of half the span):
    elsewhere the average of a constant is that constant, and masks over long laughs have few
    steps, so this costs a fraction of filtering every sample.
    """
    source = values.astype(np.float64)
    out = source.copy()
    size = max(1, round(0.5 * seconds * sample_rate))
    steps = np.flatnonzero(np.diff(source)) + 1
    if size == 1 or steps.size == 0:
        return out
    # Merge the steps' neighbourhoods [step - size, step + size) where they overlap.
    lows, highs = np.maximum(steps - size, 0), np.minimum(steps + size, out.size)
    first = np.concatenate([[True], lows[1:] > highs[:-1]])
    group_highs = np.maximum.reduceat(highs, np.flatnonzero(first))
    for low, high in zip(lows[first], group_highs, strict=True):
        start, stop = max(low - size, 0), min(high + size, out.size)
        once = ndimage.uniform_filter1d(source[start:stop], size, mode="nearest")
        smoothed = ndimage.uniform_filter1d(once, size, mode="nearest")
        out[low:high] = smoothed[low - start : high - start]
    return out
