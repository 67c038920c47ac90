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
from synthesis.headbrow.sampling import segment_loop, smooth_loop, stretch_loop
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
    sampler = HeadBrowSampler(
        library, request, smoothing_s=smoothing_s, apply_intensity=apply_intensity
    )
    return sampler.sample(indices, times)


class HeadBrowSampler:
    """:func:`sample_selection` for one request, prepared once: a live stream samples a block
    of frames each time segments become final, with a few compiled loops a block."""

    def __init__(
        self,
        library: SegmentLibrary,
        request: LaughRequest,
        *,
        smoothing_s: float = DEFAULT_SMOOTHING_S,
        apply_intensity: bool = True,
    ) -> None:
        _, self._window = _checked_options(1.0, smoothing_s)
        self._library = library
        self._arrays = (
            library.frames,
            library.offsets,
            library.intensities,
            library.intensity_slope,
        )
        self._bounds = request.boundaries
        self._durations = np.diff(self._bounds)
        self._joins = self._bounds[1:-1]
        half = self._window / 2.0
        self._reach = (self._joins - half, self._joins + half)
        lowest, highest = INTENSITY_GAIN_RANGE
        self._intensity = (request.intensity, INTENSITY_OFFSET, lowest, highest, apply_intensity)
        k, channels = self._durations.size, len(HEAD_BROW_CHANNELS)
        self._starts, self._lengths = np.empty(k, dtype=np.int64), np.empty(k, dtype=np.int64)
        self._scale = (np.empty(k), np.empty((k, channels)))
        self._jumps = np.empty((max(k - 1, 0), channels))

    def sample(self, indices: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Head/brow values at sorted ``times`` [shape=(T, 11)] for segment ``indices``."""
        indices = np.asarray(indices, dtype=np.int64)
        if indices.size != self._durations.size:
            raise SynthesisError(
                f"selection has {indices.size} segments for {self._durations.size} phonemes"
            )
        if indices.size and (indices.min() < 0 or indices.max() >= self._library.n_segments):
            raise SynthesisError(f"selection refers to segments outside the library ({indices})")
        counts = passes(self._durations, self._library.durations[indices])
        segments = (self._starts, self._lengths, counts)
        compiled(segment_loop)(
            self._arrays, indices, self._intensity, segments, self._scale, self._jumps
        )
        times = np.asarray(times, dtype=np.float64)
        values = np.empty((times.size, len(HEAD_BROW_CHANNELS)))
        phoneme = _phoneme_of(self._bounds, times)
        compiled(stretch_loop)(
            self._arrays[0], segments, self._bounds, self._durations, self._scale,
            times, phoneme, values,
        )  # fmt: skip
        if self._window > 0 and indices.size > 1:
            low, high = self._reach
            span = (
                np.searchsorted(times, low, side="right"),
                np.searchsorted(times, high, side="left"),
            )
            half = self._window / 2.0
            compiled(smooth_loop)(values, self._jumps, self._joins, times, span, half)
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
