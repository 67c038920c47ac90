"""The per-frame loops of head/brow sampling, for ``synthesize.sample_selection``.

Both are compiled by numba (:func:`synthesis.compiled.compiled`): a live stream samples a block
of frames each time segments become final, and a dozen array operations over the request cost
far more than the block's arithmetic. The loops do the same IEEE operations in the same order
as the array expressions they replaced, so their values are the same bits.
"""

from __future__ import annotations

import math

import numpy as np


def stretch_loop(  # noqa: PLR0917 (numba compiles positional parameters only)
    frames: np.ndarray,
    segments: tuple[np.ndarray, np.ndarray, np.ndarray],
    bounds: np.ndarray,
    durations: np.ndarray,
    scale: tuple[np.ndarray, np.ndarray],
    times: np.ndarray,
    phoneme: np.ndarray,
    values: np.ndarray,
) -> None:
    """Each chosen segment resampled over its phoneme, then scaled and shifted for intensity.

    ``segments`` is, per phoneme, ``(start, length, passes)``: the segment's first row in
    ``frames`` [shape=(N, 11)], its frame count and its odd number of back-and-forth passes;
    ``scale`` is ``(gains [shape=(K,)], shifts [shape=(K, 11)])``. ``phoneme`` is the phoneme
    of each of the sorted ``times``; ``values`` [shape=(T, 11)] receives the frames.
    """
    start, length, passes = segments
    gains, shifts = scale
    for n in range(times.shape[0]):
        k = phoneme[n]
        count = passes[k]
        progress = min(max((times[n] - bounds[k]) / durations[k], 0.0), 1.0) * count
        lap = min(math.floor(progress), count - 1)
        within = progress - lap
        u = within if lap % 2 == 0 else 1.0 - within
        position = u * (length[k] - 1)
        low = min(math.floor(position), length[k] - 2)
        fraction = position - low
        row = start[k] + low
        for channel in range(values.shape[1]):
            value = frames[row, channel] * (1.0 - fraction) + frames[row + 1, channel] * fraction
            values[n, channel] = value * gains[k] + shifts[k, channel]


def smooth_loop(  # noqa: PLR0917 (numba compiles positional parameters only)
    values: np.ndarray,
    jumps: np.ndarray,
    joins: np.ndarray,
    times: np.ndarray,
    span: tuple[np.ndarray, np.ndarray],
    half: float,
) -> None:
    """Add each join's two ramps (half its jump [shape=(K − 1, 11)] each side, fading over
    ``half`` s) to the frames of ``span`` = ``(first, stop)`` per join, in place."""
    first, stop = span
    for j in range(joins.shape[0]):
        for n in range(first[j], stop[j]):
            offset = times[n] - joins[j]
            ramp = 0.5 * (1.0 - abs(offset) / half) * (1.0 if offset < 0 else -1.0)
            for channel in range(values.shape[1]):
                values[n, channel] += ramp * jumps[j, channel]


def segment_loop(  # noqa: PLR0917 (numba compiles positional parameters only)
    library: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    indices: np.ndarray,
    intensity: tuple[float, float, float, float, bool],
    segments: tuple[np.ndarray, np.ndarray, np.ndarray],
    scale: tuple[np.ndarray, np.ndarray],
    jumps: np.ndarray,
) -> None:
    """Per phoneme, what sampling its chosen segment needs, written into the outputs.

    ``library`` is ``(frames, offsets, intensities, intensity_slope)`` of a segment
    library; ``intensity`` is ``(request intensity, offset, lowest gain, highest gain,
    enabled)``. Fills the start and length of ``segments`` = ``(start, length, passes)`` (the
    passes are given) and ``scale`` = ``(gains, shifts)`` as :func:`stretch_loop` takes them,
    and ``jumps`` [shape=(K − 1, 11)], each join's first position of the new segment minus the
    last of the old one, after scaling.
    """
    frames, offsets, intensities, slope = library
    wanted, offset, lowest, highest, enabled = intensity
    start, length, _ = segments
    gains, shifts = scale
    for k in range(indices.shape[0]):
        segment = indices[k]
        start[k] = offsets[segment]
        length[k] = offsets[segment + 1] - start[k]
        source = intensities[segment]
        gains[k] = (
            min(max((offset + wanted) / (offset + source), lowest), highest) if enabled else 1.0
        )
        for channel in range(frames.shape[1]):
            shifts[k, channel] = (wanted - source) * slope[channel] if enabled else 0.0
        if k:
            end = start[k - 1] + length[k - 1] - 1
            for channel in range(frames.shape[1]):
                first = frames[start[k], channel] * gains[k] + shifts[k, channel]
                last = frames[end, channel] * gains[k - 1] + shifts[k - 1, channel]
                jumps[k - 1, channel] = first - last
