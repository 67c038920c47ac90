"""The per-pseudo-phoneme library of real head and eyebrow motion segments (paper, section 4.2).

Each corpus episode is cut at its segmentation boundaries; the segment of phoneme k (from
``start`` to ``end``) is resampled at ``n = max(2, round(d · fps) + 1)`` evenly spaced times from
``start`` to ``end`` inclusive, by linear interpolation of the episode's motion. So every
segment, however short, has a first and a last position, and two segments that were neighbours
in the corpus join with zero continuity cost.

Normalisation: the continuity cost (eq. 8) sums squared differences over 11 channels in two
units (head rotation in rad, eyebrow FAPs in ENS/ES). Each channel is divided by its standard
deviation over all samples of the library, so one unit means "one typical excursion" on every
channel and no channel dominates because of its unit.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Final

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import EYEBROW_CHANNELS, HEAD_CHANNELS
from synthesis.headbrow.joins import JoinTable, join_table
from synthesis.model import Track
from synthesis.phonemes import PHONEMES

HEAD_BROW_CHANNELS: Final[tuple[str, ...]] = HEAD_CHANNELS + EYEBROW_CHANNELS
"""The 11 concatenated channels: head pitch/yaw/roll (rad) and the eyebrow FAPs 31–38."""

LIBRARY_VERSION: Final[int] = 1

ARRAY_KEYS: Final[tuple[str, ...]] = (
    "version", "channels", "frames", "offsets", "durations", "labels", "intensities", "scales",
)  # fmt: skip
"""Keys of :meth:`SegmentLibrary.to_arrays`."""

FALLBACK: Final[Mapping[str, tuple[tuple[str, ...], ...]]] = {
    "vowel": (("a", "e"), ("o", "ic", "cackle")),
    "glotstop": (("plosive",), ("click",), ("silence",)),
    "click": (("plosive",), ("glotstop",), ("silence",)),
    "plosive": (("click",), ("glotstop",), ("silence",)),
    "cackle": (("a",), ("e",), ("ic",)),
    "o": (("a",), ("e",), ("vowel",)),
    "e": (("ic",), ("a",), ("vowel",)),
    "a": (("cackle",), ("e",), ("vowel",)),
    "ic": (("e",), ("a",)),
    "grunt": (("nasal",), ("o",)),
    "nasal": (("grunt",), ("ne",)),
    "ne": (("fricative",), ("nasal",)),
    "fricative": (("ne",), ("silence",)),
    "silence": (("fricative",),),
}
"""For a class without segments, the groups of similar classes to use instead, nearest first.

The first group with any segment is used (a group's segments are pooled). A generic ``vowel``
sits between ``a`` and ``e``; stops stand in for each other; voiced calls for voiced calls;
``ne`` (nasal inhalation) and ``fricative`` (aspiration) are both breath sounds. If no group
has segments, all segments of the library are candidates.
"""


@dataclass(frozen=True, slots=True, eq=False)
class ClassView:
    """The candidates for one pseudo-phoneme, gathered once for fast selection.

    Attributes
    ----------
    indices : np.ndarray [shape=(N,)]
        Segment indices into the library.
    durations : np.ndarray [shape=(N,)]
    first, last : np.ndarray [shape=(N, 11)]
        Normalised first and last positions.
    source : tuple of str
        The classes the candidates come from (differs from the label after a fallback).
    """

    indices: np.ndarray
    durations: np.ndarray
    first: np.ndarray
    last: np.ndarray
    source: tuple[str, ...]


def _readonly(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


@dataclass(frozen=True, slots=True, eq=False)
class SegmentLibrary:
    """Real head/eyebrow motion segments per pseudo-phoneme, stored as flat arrays.

    Parameters
    ----------
    frames : np.ndarray [shape=(F, 11)]
        All segments' samples, concatenated, raw units (rad, FAPU).
    offsets : np.ndarray [shape=(S + 1,)]
        Segment ``j`` is ``frames[offsets[j]:offsets[j + 1]]`` (at least 2 samples).
    durations : np.ndarray [shape=(S,)]
        Seconds each segment lasted in the corpus.
    labels : np.ndarray [shape=(S,)]
        Pseudo-phoneme of each segment (str).
    intensities : np.ndarray [shape=(S,)]
        Intensity of the episode each segment was cut from.
    scales : np.ndarray [shape=(11,)]
        Per-channel normalisation (the channel's standard deviation over ``frames``).

    Derived on construction: ``first_normalized`` and ``last_normalized`` [shape=(S, 11)],
    ``intensity_slope`` [shape=(11,)] (see :func:`_intensity_slope`) and the per-class views;
    on first use per pair of classes, the Viterbi's join tables (:meth:`joins`).
    """

    frames: np.ndarray = field(repr=False)
    offsets: np.ndarray = field(repr=False)
    durations: np.ndarray = field(repr=False)
    labels: np.ndarray = field(repr=False)
    intensities: np.ndarray = field(repr=False)
    scales: np.ndarray
    first_normalized: np.ndarray = field(init=False, repr=False)
    last_normalized: np.ndarray = field(init=False, repr=False)
    intensity_slope: np.ndarray = field(init=False, repr=False)
    _views: dict[str, ClassView] = field(init=False, repr=False)
    _joins: dict[tuple[str, str], JoinTable] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        frames, offsets, durations, labels, intensities, scales = _checked(
            frames=self.frames,
            offsets=self.offsets,
            durations=self.durations,
            labels=self.labels,
            intensities=self.intensities,
            scales=self.scales,
        )
        for name, value in (
            ("frames", frames),
            ("offsets", offsets),
            ("durations", durations),
            ("labels", labels),
            ("intensities", intensities),
            ("scales", scales),
            ("first_normalized", frames[offsets[:-1]] / scales),
            ("last_normalized", frames[offsets[1:] - 1] / scales),
            ("intensity_slope", _intensity_slope(frames, offsets, durations, intensities)),
        ):
            object.__setattr__(self, name, _readonly(value))
        # All 14 views up front: selection then only reads (no first-call latency, no races).
        object.__setattr__(self, "_views", {})
        object.__setattr__(self, "_joins", {})
        for label in PHONEMES:
            self.view(label)

    @property
    def n_segments(self) -> int:
        return int(self.durations.size)

    @property
    def channels(self) -> tuple[str, ...]:
        return HEAD_BROW_CHANNELS

    def segment(self, index: int) -> np.ndarray:
        """Raw samples of segment ``index`` [shape=(n, 11)]."""
        return self.frames[self.offsets[index] : self.offsets[index + 1]]

    def counts(self) -> dict[str, int]:
        """Number of segments per pseudo-phoneme (all 14, zeros included)."""
        return {p: int(np.count_nonzero(self.labels == p)) for p in PHONEMES}

    def view(self, label: str) -> ClassView:
        """Candidates for pseudo-phoneme ``label``, after the :data:`FALLBACK` if it has none."""
        cached = self._views.get(label)
        if cached is None:
            indices, source = self._resolve(label)
            first, last = self.first_normalized[indices], self.last_normalized[indices]
            cached = ClassView(
                indices=_readonly(indices),
                durations=_readonly(self.durations[indices]),
                first=_readonly(first),
                last=_readonly(last),
                source=source,
            )
            self._views[label] = cached
        return cached

    def joins(self, previous: str, current: str) -> JoinTable:
        """The continuity costs from the candidates of ``previous`` to those of ``current``
        (:mod:`synthesis.headbrow.joins`), made on first use and kept with the library."""
        key = (previous, current)
        cached = self._joins.get(key)
        if cached is None:
            cached = join_table(self.view(previous).last, self.view(current).first)
            self._joins[key] = cached
        return cached

    def prepare_joins(self) -> None:
        """Make the join tables of every pair of classes now (about 0.5 s and 60 MB on the
        default library), so that no live request waits for one."""
        for previous in PHONEMES:
            for current in PHONEMES:
                self.joins(previous, current)

    def _resolve(self, label: str) -> tuple[np.ndarray, tuple[str, ...]]:
        own = np.flatnonzero(self.labels == label)
        if own.size:
            return own, (label,)
        for group in FALLBACK.get(label, ()):
            pooled = np.flatnonzero(np.isin(self.labels, group))
            if pooled.size:
                present = tuple(c for c in group if np.any(self.labels == c))
                return pooled, present
        return np.arange(self.n_segments), tuple(sorted(set(self.labels.tolist())))

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Plain numeric and str arrays (no objects) for an ``.npz`` file."""
        return {
            "version": np.array(LIBRARY_VERSION),
            "channels": np.array(HEAD_BROW_CHANNELS),
            "frames": np.asarray(self.frames),
            "offsets": np.asarray(self.offsets),
            "durations": np.asarray(self.durations),
            "labels": np.asarray(self.labels),
            "intensities": np.asarray(self.intensities),
            "scales": np.asarray(self.scales),
        }

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> SegmentLibrary:
        """Rebuild a library from :meth:`to_arrays` output; raises SynthesisError if malformed."""
        missing = [k for k in ARRAY_KEYS if k not in arrays]
        if missing:
            raise SynthesisError(f"segment library lacks arrays {missing}")
        version = int(np.asarray(arrays["version"]))
        if version != LIBRARY_VERSION:
            raise SynthesisError(f"segment library version {version} is not {LIBRARY_VERSION}")
        channels = tuple(str(c) for c in np.asarray(arrays["channels"]).tolist())
        if channels != HEAD_BROW_CHANNELS:
            raise SynthesisError(f"segment library channels {channels} are not the head/brow 11")
        return cls(
            frames=np.asarray(arrays["frames"]),
            offsets=np.asarray(arrays["offsets"]),
            durations=np.asarray(arrays["durations"]),
            labels=np.asarray(arrays["labels"]),
            intensities=np.asarray(arrays["intensities"]),
            scales=np.asarray(arrays["scales"]),
        )


def _intensity_slope(
    frames: np.ndarray, offsets: np.ndarray, durations: np.ndarray, intensities: np.ndarray
) -> np.ndarray:
    """Change of the mean pose per unit of episode intensity [shape=(11,)] (raw units).

    The duration-weighted least-squares slope of each segment's mean position on its episode's
    intensity: in the corpus strong laughs tilt the head back and frown, a posture that
    scaling alone cannot produce from a calm segment. 0 if intensities do not vary.
    """
    means = np.add.reduceat(frames, offsets[:-1], axis=0) / np.diff(offsets)[:, None]
    centred = intensities - np.average(intensities, weights=durations)
    spread = float(np.sum(durations * centred * centred))
    if spread < 1e-9 * float(np.sum(durations)):
        return np.zeros(frames.shape[1])
    return (durations * centred) @ (means - np.average(means, axis=0, weights=durations)) / spread


def _checked(
    *,
    frames: object,
    offsets: object,
    durations: object,
    labels: object,
    intensities: object,
    scales: object,
) -> tuple[np.ndarray, ...]:
    frames_a = np.array(frames, dtype=np.float64)
    offsets_a = np.array(offsets, dtype=np.int64)
    durations_a = np.array(durations, dtype=np.float64)
    labels_a = np.array(labels, dtype=str)
    intensities_a = np.array(intensities, dtype=np.float64)
    scales_a = np.array(scales, dtype=np.float64)
    n = durations_a.size
    if n == 0:
        raise SynthesisError("a segment library needs at least one segment (got 0)")
    if frames_a.ndim != 2 or frames_a.shape[1] != len(HEAD_BROW_CHANNELS):
        raise SynthesisError(f"library frames must have shape (F, 11), got {frames_a.shape}")
    if offsets_a.shape != (n + 1,) or offsets_a[0] != 0 or offsets_a[-1] != len(frames_a):
        raise SynthesisError(
            f"library offsets {offsets_a.shape} do not tile {len(frames_a)} frames"
        )
    if np.any(np.diff(offsets_a) < 2):
        bad = int(np.argmax(np.diff(offsets_a) < 2))
        raise SynthesisError(f"library segment {bad} has fewer than 2 samples")
    if labels_a.shape != (n,) or intensities_a.shape != (n,):
        raise SynthesisError(f"library labels/intensities must have {n} entries")
    unknown = sorted(set(labels_a.tolist()) - set(PHONEMES))
    if unknown:
        raise SynthesisError(f"library has unknown pseudo-phoneme labels {unknown}")
    if not (np.all(np.isfinite(frames_a)) and np.all(durations_a > 0)):
        raise SynthesisError("library frames must be finite and durations > 0")
    if scales_a.shape != (len(HEAD_BROW_CHANNELS),) or not np.all(scales_a > 0):
        raise SynthesisError(f"library scales must be 11 values > 0, got {scales_a}")
    return frames_a, offsets_a, durations_a, labels_a, intensities_a, scales_a


@dataclass(frozen=True, slots=True, eq=False)
class EpisodeSegments:
    """The segments of one episode before they join a library."""

    frames: np.ndarray
    lengths: np.ndarray
    durations: np.ndarray
    labels: tuple[str, ...]
    intensity: float


def cut_segments(
    motion: Track, boundaries: np.ndarray, labels: Iterable[str], *, intensity: float
) -> EpisodeSegments:
    """Cut one episode's head/brow motion at its phoneme ``boundaries`` (s) [shape=(K + 1,)]."""
    values = motion.select(HEAD_BROW_CHANNELS).values
    frame_times = np.arange(values.shape[0]) / motion.fps
    durations = np.diff(boundaries)
    lengths = np.maximum(2, np.round(durations * motion.fps).astype(np.int64) + 1)
    spans = zip(boundaries[:-1], boundaries[1:], lengths, strict=True)
    times = np.concatenate([np.linspace(a, b, n) for a, b, n in spans])
    frames = np.column_stack(
        [np.interp(times, frame_times, values[:, c]) for c in range(values.shape[1])]
    )
    return EpisodeSegments(frames, lengths, durations, tuple(labels), float(intensity))


def library_from_cuts(cuts: Iterable[EpisodeSegments]) -> SegmentLibrary:
    """Join cut episodes into a library, segments grouped by class in the paper's order."""
    cuts = list(cuts)
    if not cuts or not any(c.durations.size for c in cuts):
        raise SynthesisError("cannot build a segment library from zero segments")
    lengths = np.concatenate([c.lengths for c in cuts])
    labels = np.array([label for c in cuts for label in c.labels], dtype=str)
    intensities = np.concatenate([np.full(c.durations.size, c.intensity) for c in cuts])
    durations = np.concatenate([c.durations for c in cuts])
    frames = np.concatenate([c.frames for c in cuts])
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    order = np.argsort([PHONEMES.index(p) for p in labels], kind="stable")
    pieces = [frames[starts[j] : starts[j] + lengths[j]] for j in order]
    scales = frames.std(axis=0)
    scales = np.where(scales > 1e-12, scales, 1.0)
    return SegmentLibrary(
        frames=np.concatenate(pieces),
        offsets=np.concatenate([[0], np.cumsum(lengths[order])]),
        durations=durations[order],
        labels=labels[order],
        intensities=intensities[order],
        scales=scales,
    )
