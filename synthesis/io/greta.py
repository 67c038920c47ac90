"""Greta laugh folders: the files Greta's laughter player reads.

``phoSeqIndex0.txt``
    Pseudo-phoneme indices 1..14 in :data:`~synthesis.PHONEMES` order (1 = silence, 14 = vowel).
``durSeq0.txt``
    The duration of each as a whole number of frames at 25 fps.
``pitchFeature.txt``, ``energyFeature.txt``
    Pitch (Hz, 0 = unvoiced) and energy (RMS amplitude) at 100 frames/s. Optional, but together.

Values are separated by any whitespace. A phoneme of 0 frames is dropped, with a warning, as
Greta's player does (``delete0DurationPhoneme``; Greta's own data has them). Writing
quantises: each boundary between phonemes is rounded to the nearest 25 fps frame (so the total
moves by at most 20 ms), a phoneme shorter than one frame keeps one frame, and prosody is padded
or trimmed to the quantised total.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from synthesis.errors import SynthesisError, SynthesisWarning
from synthesis.io._common import (
    RequestParts,
    located,
    parse_integer,
    parse_number,
    quote,
    read_text,
    rounded_boundaries,
)
from synthesis.model import LaughRequest, Phoneme, Prosody, fit_prosody
from synthesis.phonemes import PHONEMES, phoneme_index

FPS = 25.0
"""Frames per second of ``durSeq0.txt``."""

PROSODY_RATE = 100.0
"""Frames per second of ``pitchFeature.txt`` and ``energyFeature.txt``."""

PHONEMES_FILE = "phoSeqIndex0.txt"
DURATIONS_FILE = "durSeq0.txt"
PITCH_FILE = "pitchFeature.txt"
ENERGY_FILE = "energyFeature.txt"


def read(folder: Path) -> RequestParts:
    """Read a Greta laugh folder; errors name the file inside it."""
    indices = _integers(folder / PHONEMES_FILE, "phoneme index")
    durations = _integers(folder / DURATIONS_FILE, "duration")
    if len(indices) != len(durations):
        raise SynthesisError(
            f"{folder}: {DURATIONS_FILE} has {len(durations)} durations but {PHONEMES_FILE} has "
            f"{len(indices)} phoneme indices"
        )
    phonemes, dropped = [], []
    for position, (index, frames) in enumerate(zip(indices, durations, strict=True), start=1):
        if not 1 <= index <= len(PHONEMES):
            with located(folder / PHONEMES_FILE):
                raise SynthesisError(f"value {position} is not an index 1..14 ({index})")
        if frames < 0:
            with located(folder / DURATIONS_FILE):
                raise SynthesisError(f"duration {position} must be >= 0 frames ({frames})")
        if frames == 0:
            dropped.append(position)
            continue
        phonemes.append(Phoneme(PHONEMES[index - 1], frames / FPS))
    if dropped:
        _warn_dropped(folder / DURATIONS_FILE, dropped, kept=len(phonemes))
    return RequestParts(tuple(phonemes), _prosody(folder))


def _warn_dropped(path: Path, positions: list[int], *, kept: int) -> None:
    listed = ", ".join(str(p) for p in positions[:10]) + (", ..." if len(positions) > 10 else "")
    if not kept:
        raise SynthesisError(f"{path}: every duration is 0 frames (nothing to laugh)")
    # stacklevel 4 points past read and read_request at their caller.
    warnings.warn(
        f"{path}: dropped {len(positions)} phoneme(s) of 0 frames, as Greta does "
        f"(positions {listed})",
        SynthesisWarning,
        stacklevel=4,
    )


def write(request: LaughRequest, folder: Path) -> None:
    """Write ``request`` as a Greta laugh folder (created if missing), quantised to 25 fps."""
    folder.mkdir(parents=True, exist_ok=True)
    frames = quantised_frames(request)
    indices = [phoneme_index(label) + 1 for label in request.labels]
    _write_values(folder / PHONEMES_FILE, [str(i) for i in indices])
    _write_values(folder / DURATIONS_FILE, [str(int(n)) for n in frames])
    if request.prosody is not None:
        prosody = request.prosody
        if prosody.rate != PROSODY_RATE:
            raise SynthesisError(
                f"{folder}: Greta prosody is at {PROSODY_RATE:.0f} frames/s, the request's at "
                f"{prosody.rate!r}"
            )
        # Greta's player expects prosody to span the quantised durations exactly.
        prosody, _ = fit_prosody(prosody, int(frames.sum()) / FPS, tolerance=np.inf)
        _write_values(folder / PITCH_FILE, [repr(v) for v in prosody.pitch.tolist()])
        _write_values(folder / ENERGY_FILE, [repr(v) for v in prosody.energy.tolist()])


def quantised_frames(request: LaughRequest) -> np.ndarray:
    """Each phoneme's duration in whole 25 fps frames (boundaries rounded, at least 1 frame)."""
    return np.diff(rounded_boundaries(request.boundaries, FPS))


def _prosody(folder: Path) -> Prosody | None:
    pitch_path, energy_path = folder / PITCH_FILE, folder / ENERGY_FILE
    if not pitch_path.exists() and not energy_path.exists():
        return None
    pitch = _numbers(pitch_path, "pitch")
    energy = _numbers(energy_path, "energy")
    with located(folder):
        if pitch.size != energy.size:
            raise SynthesisError(
                f"{PITCH_FILE} has {pitch.size} values but {ENERGY_FILE} has {energy.size}"
            )
        return Prosody(PROSODY_RATE, pitch, energy)


def _integers(path: Path, what: str) -> list[int]:
    with located(path):
        tokens = read_text(path).split()
        return [parse_integer(t, what=f"{what} {i}") for i, t in enumerate(tokens, start=1)]


def _numbers(path: Path, what: str) -> np.ndarray:
    with located(path):
        tokens = read_text(path).split()
        values = [parse_number(t, what=f"{what} {i}") for i, t in enumerate(tokens, start=1)]
        array = np.array(values, dtype=np.float64)
        negative = np.flatnonzero(array < 0)
        if negative.size:
            first = int(negative[0])
            raise SynthesisError(f"{what} {first + 1} must be >= 0 ({quote(values[first])})")
        return array


def _write_values(path: Path, values: list[str]) -> None:
    path.write_text(" ".join(values) + "\n", encoding="utf-8")
