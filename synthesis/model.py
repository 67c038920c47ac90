"""The values that travel through laughlab: phoneme segments, prosody, laugh requests, motion.

All are frozen dataclasses that check themselves in ``__post_init__`` and raise
:class:`~synthesis.errors.SynthesisError` with the offending value quoted. Arrays are stored
read-only so a value cannot change after it has been checked.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Self

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.phonemes import normalize_label

MAX_REQUEST_SECONDS = 600.0
"""Longest laugh request accepted (10 minutes): longer input is almost surely a unit mistake."""

MAX_PHONEMES = 5000
"""Most pseudo-phonemes in one request: a 10-minute laugh at 8 segments a second (laughs have
4–5 calls a second, each a call and an onset). More is not a laugh, and would cost minutes."""

PROSODY_RATE = 100.0
"""Frames per second of prosody as Praat computes it for laughlab (10 ms steps)."""

MAX_MOTION_VALUE = 1e5
"""Largest magnitude a motion channel may take: face FAPs reach a few thousand FAPU (1024 shuts
an eyelid) and rotations a few radians; anything near 1e5 is a broken file, not motion."""

MIN_FPS, MAX_FPS = 1.0, 1000.0
"""Frame rates laughlab synthesizes, renders and reads motion at."""


def check_phoneme_count(count: int) -> None:
    """Refuse a request of more than :data:`MAX_PHONEMES` segments (readers call it early)."""
    if count > MAX_PHONEMES:
        raise SynthesisError(
            f"{count} pseudo-phonemes are more than a laugh request may hold ({MAX_PHONEMES})"
        )


def check_seed(seed: object) -> int:
    """``seed`` as a non-negative int, or :class:`SynthesisError` (the one check of a seed: the
    contour, the voice, the realizer and the commands refuse the same values in the same words).
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SynthesisError(f"seed={seed!r} must be a non-negative integer")
    return int(seed)


def check_fps(fps: object) -> float:
    """``fps`` as a float in :data:`MIN_FPS`..:data:`MAX_FPS`, or :class:`SynthesisError`.

    The one check of a frame rate: the realizer, every motion model, tracks and the commands
    all use it, so they accept and refuse the same rates with the same words.
    """
    try:
        rate = float(fps)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SynthesisError(f"fps={fps!r} must be a number in 1..1000") from None
    if not (math.isfinite(rate) and MIN_FPS <= rate <= MAX_FPS):
        raise SynthesisError(f"fps={fps!r} must be in 1..1000")
    return rate


def _frozen_array(values: object, *, name: str, ndim: int) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    if array.ndim != ndim:
        raise SynthesisError(f"{name} must have {ndim} dimension(s), got shape {array.shape}")
    bad = ~np.isfinite(array)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise SynthesisError(
            f"{name} must be finite; value {float(array[index])!r} at index {index}"
        )
    array.setflags(write=False)
    return array


@dataclass(frozen=True, slots=True)
class Phoneme:
    """One pseudo-phoneme segment: a label from :data:`~synthesis.PHONEMES` and its duration (s).

    ``sil`` and other accepted aliases are normalised to the canonical label.
    """

    label: str
    duration: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "label", normalize_label(str(self.label)))
        duration = float(self.duration)
        if not math.isfinite(duration) or duration <= 0:
            raise SynthesisError(f"duration={self.duration!r} must be > 0 (phoneme {self.label!r})")
        if duration > MAX_REQUEST_SECONDS:
            raise SynthesisError(
                f"duration={duration:.4g} s is longer than {MAX_REQUEST_SECONDS:.0f} s, the most "
                f"a laugh request may last (phoneme {self.label!r})"
            )
        object.__setattr__(self, "duration", duration)


@dataclass(frozen=True, slots=True)
class Prosody:
    """Pitch (Hz, 0 = unvoiced) and energy (RMS amplitude, ≥ 0) at ``rate`` frames per second.

    Parameters
    ----------
    rate : float
        Frames per second (laughlab uses 100, as Praat with 10 ms steps).
    pitch : np.ndarray [shape=(T,)]
    energy : np.ndarray [shape=(T,)]
    """

    rate: float
    pitch: np.ndarray
    energy: np.ndarray

    def __post_init__(self) -> None:
        rate = float(self.rate)
        if not math.isfinite(rate) or rate <= 0:
            raise SynthesisError(f"prosody rate={self.rate!r} must be > 0")
        object.__setattr__(self, "rate", rate)
        pitch = _frozen_array(self.pitch, name="pitch", ndim=1)
        energy = _frozen_array(self.energy, name="energy", ndim=1)
        if pitch.shape != energy.shape:
            raise SynthesisError(
                f"pitch and energy must have the same length ({pitch.size} != {energy.size})"
            )
        for name, values in (("pitch", pitch), ("energy", energy)):
            if values.size and values.min() < 0:
                index = int(values.argmin())
                raise SynthesisError(
                    f"{name} must be >= 0; value {float(values[index])!r} at frame {index}"
                )
        object.__setattr__(self, "pitch", pitch)
        object.__setattr__(self, "energy", energy)

    @property
    def n_frames(self) -> int:
        return int(self.pitch.size)

    @property
    def duration(self) -> float:
        """Seconds covered by the frames."""
        return self.n_frames / self.rate

    @property
    def voiced(self) -> np.ndarray:
        """Boolean mask of voiced frames (pitch > 0)."""
        return self.pitch > 0


@dataclass(frozen=True, slots=True)
class LaughRequest:
    """What the synthesizer is asked to laugh: segments, optional prosody and an intensity.

    Parameters
    ----------
    phonemes : tuple of Phoneme
        Contiguous segments, first starting at t = 0.
    prosody : Prosody or None
        If given, must cover the segments within one frame (readers use :func:`fit_prosody`
        to pad or trim small mismatches first).
    intensity : float
        In [0, 1]; scales amplitude and kind of movement and the loudness of the voice.
    """

    phonemes: tuple[Phoneme, ...]
    prosody: Prosody | None = None
    intensity: float = 0.8
    _boundaries: np.ndarray = field(init=False, repr=False, compare=False)
    """Kept from the checks: every part of the realizer asks for them."""

    def __post_init__(self) -> None:
        phonemes = tuple(self.phonemes)
        if not phonemes:
            raise SynthesisError("a laugh request needs at least one phoneme (got 0)")
        check_phoneme_count(len(phonemes))
        for i, phoneme in enumerate(phonemes):
            if not isinstance(phoneme, Phoneme):
                raise SynthesisError(f"phoneme {i} must be a Phoneme, got {phoneme!r}")
        object.__setattr__(self, "phonemes", phonemes)
        intensity = float(self.intensity)
        if not (0.0 <= intensity <= 1.0):
            raise SynthesisError(f"intensity={self.intensity!r} must be in [0, 1]")
        object.__setattr__(self, "intensity", intensity)
        boundaries = np.concatenate([[0.0], np.cumsum([p.duration for p in phonemes])])
        boundaries.setflags(write=False)
        object.__setattr__(self, "_boundaries", boundaries)
        total = self.duration
        if total > MAX_REQUEST_SECONDS:
            raise SynthesisError(
                f"laugh request lasts {total:.1f} s, longer than {MAX_REQUEST_SECONDS:.0f} s"
            )
        if self.prosody is not None:
            shortfall = total - self.prosody.duration
            if abs(shortfall) > 1.5 / self.prosody.rate:
                raise SynthesisError(
                    f"prosody covers {self.prosody.duration:.3f} s but the phonemes last "
                    f"{total:.3f} s (use fit_prosody to pad or trim)"
                )

    @property
    def duration(self) -> float:
        return float(self._boundaries[-1])

    @property
    def labels(self) -> tuple[str, ...]:
        return tuple(p.label for p in self.phonemes)

    @property
    def boundaries(self) -> np.ndarray:
        """Start times of each phoneme plus the end time, seconds [shape=(K + 1,)], read-only."""
        return self._boundaries

    @classmethod
    def from_intervals(
        cls,
        intervals: Iterable[tuple[float, float, str]],
        *,
        prosody: Prosody | None = None,
        intensity: float = 0.8,
        tolerance: float = 1e-3,
        names: Sequence[str] | None = None,
    ) -> LaughRequest:
        """Build a request from ``(start, end, label)`` intervals, checking they tile time.

        The first interval must start at 0 (within ``tolerance`` seconds); each next one must
        start where the previous ended. Overlaps and gaps raise :class:`SynthesisError`, whose
        message names the interval as the file does (``names[i]``: ``intervals [2]``,
        ``line 3``), or else ``segment k`` counting from 1.
        """
        phonemes = []
        previous_end = 0.0
        for i, (start, end, label) in enumerate(intervals):
            if i == MAX_PHONEMES:
                check_phoneme_count(i + 1)
            name = names[i] if names is not None else f"segment {i + 1}"
            if not (math.isfinite(start) and math.isfinite(end)):
                raise SynthesisError(f"{name} has a non-finite time ({start!r}, {end!r})")
            if i == 0 and start < -tolerance:
                raise SynthesisError(f"{name} ({label!r}) starts at {start:.4f} s, before t = 0")
            if start < previous_end - tolerance:
                raise SynthesisError(
                    f"{name} ({label!r}) starts at {start:.4f} s, overlapping the previous "
                    f"one which ends at {previous_end:.4f} s"
                )
            if start > previous_end + tolerance:
                where = "not at 0" if i == 0 else f"the previous one ends at {previous_end:.4f} s"
                raise SynthesisError(
                    f"gap before {name} ({label!r}): starts at {start:.4f} s, {where}"
                )
            try:
                phonemes.append(Phoneme(label, end - previous_end))
            except SynthesisError as error:
                raise SynthesisError(f"{name} ({start:.4f}-{end:.4f} s): {error}") from None
            previous_end = end
        return cls(tuple(phonemes), prosody=prosody, intensity=intensity)


def fit_prosody(
    prosody: Prosody, duration: float, *, tolerance: float = 0.5
) -> tuple[Prosody, str]:
    """Pad (repeating the edge frame) or trim ``prosody`` to cover exactly ``duration`` seconds.

    Returns the fitted prosody and a note describing the repair ("" if none was needed).

    Raises
    ------
    SynthesisError
        If the mismatch exceeds ``tolerance`` seconds.
    """
    wanted = round(duration * prosody.rate)
    have = prosody.n_frames
    if have == wanted:
        return prosody, ""
    mismatch = (wanted - have) / prosody.rate
    if abs(mismatch) > tolerance:
        raise SynthesisError(
            f"prosody covers {have / prosody.rate:.3f} s but the phonemes last {duration:.3f} s "
            f"(mismatch {mismatch:+.3f} s exceeds {tolerance} s)"
        )
    if have == 0:
        pitch, energy = np.zeros(wanted), np.zeros(wanted)
    elif wanted > have:
        pitch = np.concatenate([prosody.pitch, np.zeros(wanted - have)])
        energy = np.pad(prosody.energy, (0, wanted - have), mode="edge")
    else:
        pitch, energy = prosody.pitch[:wanted], prosody.energy[:wanted]
    action = "padded" if wanted > have else "trimmed"
    note = f"prosody {action} by {abs(mismatch):.3f} s to cover the phonemes ({duration:.3f} s)"
    return Prosody(prosody.rate, pitch, energy), note


@dataclass(frozen=True, slots=True)
class Channel:
    """A named motion channel and its unit (a FAPU name such as ``MNS``, or ``rad``)."""

    name: str
    unit: str

    def __post_init__(self) -> None:
        if not self.name or any(c.isspace() for c in self.name):
            raise SynthesisError(f"channel name {self.name!r} must be non-empty, without spaces")


@dataclass(frozen=True, slots=True)
class Track:
    """Motion sampled at ``fps``: named channels with units and their values.

    Parameters
    ----------
    fps : float
    channels : tuple of Channel [shape=(C,)]
    values : np.ndarray [shape=(T, C)]
    """

    fps: float
    channels: tuple[Channel, ...]
    values: np.ndarray = field(repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "fps", check_fps(self.fps))
        channels = tuple(self.channels)
        names = [c.name for c in channels]
        if len(set(names)) < len(names):
            duplicates = sorted({n for n in names if names.count(n) > 1})
            raise SynthesisError(f"duplicate channel names {duplicates}")
        object.__setattr__(self, "channels", channels)
        values = _frozen_array(self.values, name="values", ndim=2)
        if values.shape[1] != len(channels):
            raise SynthesisError(
                f"values have {values.shape[1]} columns but there are {len(channels)} channels"
            )
        magnitude = np.abs(values)
        if values.size and magnitude.max() > MAX_MOTION_VALUE:
            frame, column = np.unravel_index(int(np.argmax(magnitude)), values.shape)
            raise SynthesisError(
                f"values must stay within ±{MAX_MOTION_VALUE:g}; {values[frame, column]:.4g} at "
                f"frame {frame}, channel {channels[column].name!r}"
            )
        object.__setattr__(self, "values", values)

    @classmethod
    def from_names(
        cls, fps: float, names: Sequence[str], units: Sequence[str], values: np.ndarray
    ) -> Self:
        if len(names) != len(units):
            raise SynthesisError(f"{len(names)} channel names but {len(units)} units")
        return cls(fps, tuple(Channel(n, u) for n, u in zip(names, units, strict=True)), values)

    @property
    def n_frames(self) -> int:
        return int(self.values.shape[0])

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.channels)

    def index(self, name: str) -> int:
        for i, channel in enumerate(self.channels):
            if channel.name == name:
                return i
        raise SynthesisError(f"no channel named {name!r} (have {', '.join(self.names)})")

    def column(self, name: str) -> np.ndarray:
        """Values of one channel [shape=(T,)]."""
        return self.values[:, self.index(name)]

    def select(self, names: Sequence[str]) -> Track:
        """A track with only ``names``, in that order."""
        columns = [self.index(n) for n in names]
        return Track(self.fps, tuple(self.channels[i] for i in columns), self.values[:, columns])


@dataclass(frozen=True, slots=True)
class Animation(Track):
    """The synthesizer's output: all face, head and body channels of one performance.

    Frame ``i`` shows time ``i / fps`` seconds, the same t = 0 as the laugh's sound.
    """

    @classmethod
    def stack(cls, fps: float, tracks: Sequence[Track]) -> Animation:
        """Join tracks of equal length and fps side by side."""
        if not tracks:
            raise SynthesisError("cannot stack zero tracks")
        lengths = {t.n_frames for t in tracks}
        if len(lengths) != 1:
            raise SynthesisError(f"tracks to stack differ in length: {sorted(lengths)} frames")
        rates = {t.fps for t in tracks}
        if rates != {float(fps)}:
            raise SynthesisError(f"tracks to stack have fps {sorted(rates)}, expected {fps}")
        channels = tuple(c for t in tracks for c in t.channels)
        return cls(fps, channels, np.hstack([t.values for t in tracks]))
