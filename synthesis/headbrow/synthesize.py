"""Head and eyebrow motion from the selected segments: stretch, loop, scale, smooth the joins.

Stretching
    Each segment is resampled linearly to its phoneme's duration, output frame ``i`` showing
    time ``i / fps``. A segment that would be stretched more than :data:`MAX_STRETCH` times is
    instead played back and forth ("ping-pong") an odd number of passes, each stretched between
    1 and ``MAX_STRETCH`` times: the motion stays alive and continuous through a 5 s silence,
    and still starts at the segment's first position and ends at its last, as the continuity
    cost assumed.
Intensity
    The paper has none here. In the corpus, head and brow movements grow with the laugh's
    intensity, roughly in proportion to ``INTENSITY_OFFSET + intensity``, and strong laughs
    tilt the head back and frown. Each segment is scaled (around the neutral pose 0) by the
    ratio of that factor for the request and for the episode the segment came from, clipped to
    [0.5, 2], then shifted by ``library.intensity_slope · (request − episode intensity)``, the
    corpus's change of mean pose with intensity.
Smoothing
    At each join the jump ``Δ = first(s_k) − last(s_{k−1})`` is split in two linear ramps over
    ``smoothing_s`` centred on the boundary: the end of ``s_{k−1}`` is raised by up to Δ/2 and
    the start of ``s_k`` lowered by up to Δ/2, so the motion is continuous at the boundary and
    untouched outside the window. Ramps of close joins add up and stay continuous. A sampled
    jump shrinks to ``Δ / (fps · smoothing_s)``.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np

from synthesis.compiled import compiled
from synthesis.errors import SynthesisError
from synthesis.faps import channel_unit
from synthesis.headbrow.library import HEAD_BROW_CHANNELS, SegmentLibrary
from synthesis.headbrow.sampling import smooth_loop, stretch_loop
from synthesis.headbrow.select import DEFAULT_GAMMA, Method, Selection, select_segments
from synthesis.model import LaughRequest, Track, check_fps

DEFAULT_SMOOTHING_S: Final[float] = 0.12
"""Width of the linear ramps at each join: three frames at the corpus's 25 fps, short enough to
keep a 60 ms aspiration's own motion, long enough to turn a jump into a slope."""

MAX_STRETCH: Final[float] = 3.0
"""Longest linear stretch of one segment; longer phonemes play the segment back and forth."""

INTENSITY_OFFSET: Final[float] = 0.4
"""Movement amplitude grows like ``INTENSITY_OFFSET + intensity`` in the corpus."""

INTENSITY_GAIN_RANGE: Final[tuple[float, float]] = (0.5, 2.0)


def synthesize_head_brow(
    library: SegmentLibrary,
    request: LaughRequest,
    *,
    fps: float,
    gamma: float = DEFAULT_GAMMA,
    method: Method = "viterbi",
    smoothing_s: float = DEFAULT_SMOOTHING_S,
    seed: int = 0,
) -> tuple[Track, Selection]:
    """Head rotation and eyebrow FAPs for ``request`` by segment concatenation.

    Parameters
    ----------
    library : SegmentLibrary
    request : LaughRequest
    fps : float
        Output frame rate; frame ``i`` shows time ``i / fps``.
    gamma, method, seed
        As for :func:`select_segments`.
    smoothing_s : float
        Width (s) of the linear smoothing at joins; 0 leaves the joins as they are.

    Returns
    -------
    track : Track
        ``round(request.duration * fps)`` frames of the 11 head/brow channels.
    selection : Selection
    """
    selection = select_segments(library, request, gamma=gamma, method=method, seed=seed)
    track = render_selection(library, request, selection, fps=fps, smoothing_s=smoothing_s)
    return track, selection


def render_selection(
    library: SegmentLibrary,
    request: LaughRequest,
    selection: Selection,
    *,
    fps: float,
    smoothing_s: float = DEFAULT_SMOOTHING_S,
    apply_intensity: bool = True,
) -> Track:
    """The motion of an existing :class:`Selection` (see the module notes).

    Returns
    -------
    Track
        [shape=(round(request.duration * fps), 11)]
    """
    rate, window = _checked_options(fps, smoothing_s)
    indices = np.asarray(selection.indices, dtype=np.int64)
    times = np.arange(round(request.duration * rate)) / rate
    values = sample_selection(
        library, request, indices, times, smoothing_s=window, apply_intensity=apply_intensity
    )
    units = [channel_unit(c) for c in HEAD_BROW_CHANNELS]
    return Track.from_names(rate, HEAD_BROW_CHANNELS, units, values)


def sample_selection(
    library: SegmentLibrary,
    request: LaughRequest,
    indices: np.ndarray,
    times: np.ndarray,
    *,
    smoothing_s: float = DEFAULT_SMOOTHING_S,
    apply_intensity: bool = True,
) -> np.ndarray:
    """Head/brow values at sorted ``times`` (s) for chosen segment ``indices`` [shape=(T, 11)].

    A value at t depends only on the segments of the phonemes within ``smoothing_s / 2`` of
    t, so a live stream can sample frames as soon as those segments are chosen.
    """
    _, window = _checked_options(1.0, smoothing_s)
    if indices.size != len(request.phonemes):
        raise SynthesisError(
            f"selection has {indices.size} segments for {len(request.phonemes)} phonemes"
        )
    if indices.size and (indices.min() < 0 or indices.max() >= library.n_segments):
        raise SynthesisError(f"selection refers to segments outside the library ({indices})")
    gains, shifts = _intensity_transform(
        library, indices, request.intensity, enabled=apply_intensity
    )
    bounds = request.boundaries
    durations = np.diff(bounds)
    start = library.offsets[indices]
    length = library.offsets[indices + 1] - start
    segments = (start, length, passes(durations, library.durations[indices]))
    values = np.empty((times.size, len(HEAD_BROW_CHANNELS)))
    times = np.asarray(times, dtype=np.float64)
    phoneme = _phoneme_of(bounds, times)
    scale = (gains, shifts)
    compiled(stretch_loop)(
        library.frames, segments, bounds, durations, scale, times, phoneme, values
    )
    if window > 0 and indices.size > 1:
        first = library.frames[start] * gains[:, None] + shifts
        last = library.frames[start + length - 1] * gains[:, None] + shifts
        joins, half = bounds[1:-1], window / 2.0
        span = (
            np.searchsorted(times, joins - half, side="right"),
            np.searchsorted(times, joins + half, side="left"),
        )
        compiled(smooth_loop)(values, first[1:] - last[:-1], joins, times, span, half)
    return values


def _checked_options(fps: float, smoothing_s: float) -> tuple[float, float]:
    rate, window = check_fps(fps), float(smoothing_s)
    if not math.isfinite(window) or window < 0:
        raise SynthesisError(f"smoothing_s={smoothing_s!r} must be >= 0")
    return rate, window


def _phoneme_of(boundaries: np.ndarray, times: np.ndarray) -> np.ndarray:
    ends = boundaries[1:]
    return np.minimum(np.searchsorted(ends, times, side="right"), ends.size - 1)


def passes(phoneme_duration: np.ndarray, segment_duration: np.ndarray) -> np.ndarray:
    """Odd number of back-and-forth passes so no pass is stretched beyond :data:`MAX_STRETCH`."""
    ratio = np.asarray(phoneme_duration) / np.asarray(segment_duration)
    count = np.maximum(1, np.ceil(ratio / MAX_STRETCH - 1e-12)).astype(np.int64)
    return np.where(count % 2 == 0, count + 1, count)


def _intensity_transform(
    library: SegmentLibrary, indices: np.ndarray, intensity: float, *, enabled: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Per chosen segment, the gain [shape=(K,)] and shift [shape=(K, 11)] for ``intensity``."""
    if not enabled:
        return np.ones(indices.size), np.zeros((indices.size, len(HEAD_BROW_CHANNELS)))
    source = library.intensities[indices]
    ratio = (INTENSITY_OFFSET + intensity) / (INTENSITY_OFFSET + source)
    shifts = np.outer(intensity - source, library.intensity_slope)
    return np.clip(ratio, *INTENSITY_GAIN_RANGE), shifts
