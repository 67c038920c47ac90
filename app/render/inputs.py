"""What ``render`` and ``play`` accept: an animation file, or a laugh request to perform."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from app.errors import CommandError
from synthesis.model import Animation

if TYPE_CHECKING:
    from synthesis.transcription import Transcriber
    from synthesis.voice.voices import Room, VoiceName

ANIMATION_SUFFIXES = (".npz", ".fap", ".bap", ".csv")
"""Suffixes that are always animation files (a ``.csv`` is a Live Link Face capture); a
``.json`` is one if it says so."""


@dataclass(frozen=True, slots=True)
class Playable:
    """An animation to show and, when it came from a laugh request, the laugh's sound."""

    animation: Animation
    sound: np.ndarray | None = field(default=None, repr=False)
    """Mono float samples at ``sample_rate``, t = 0 at frame 0."""
    sample_rate: int = 44100
    recorded: bool = False
    """Whether the sound is a recording, kept sample for sample (lossless in a video)."""


def _is_animation_json(path: Path) -> bool:
    with path.open("rb") as handle:
        head = handle.read(4096)
    return b'"channels"' in head or b"laughlab-animation" in head


def is_animation_file(path: Path) -> bool:
    """Whether ``path`` holds an animation (written by ``laughlab synth``, Greta or an iPhone's
    Live Link Face), not a request."""
    suffix = path.suffix.lower()
    return suffix in ANIMATION_SUFFIXES or (suffix == ".json" and _is_animation_json(path))


def load_playable(
    path: Path,
    *,
    model: Path | None = None,
    sample_rate: int = 44100,
    seed: int = 0,
    voice: VoiceName = "female",
    room: Room = "small",
) -> Playable:
    """The animation to show for ``path``: read directly, or performed from a laugh request
    with the model in ``model`` (default: the shipped one, read only when needed).

    Raises
    ------
    CommandError
        If ``path`` is missing.
    """
    from synthesis.bundle import load_model_or_default
    from synthesis.formats import read_animation
    from synthesis.io import RECORDING_SUFFIXES, read_recording, read_request
    from synthesis.perform import perform

    if not path.exists():
        raise CommandError(f"{path}: no such file or folder")
    if is_animation_file(path):
        return Playable(read_animation(path))
    if path.suffix.lower() in RECORDING_SUFFIXES:
        laugh_model = load_model_or_default(model)
        recording = read_recording(path, transcriber=laugh_model.require_transcriber())
        rate = recording.sample_rate
        performed = perform(recording, laugh_model, sample_rate=rate, seed=seed)
        return Playable(performed.motion(), performed.voice(), rate, recorded=True)
    request = read_request(path)
    performance = perform(
        request,
        load_model_or_default(model),
        sample_rate=sample_rate,
        seed=seed,
        voice=voice,
        room=room,
    )
    return Playable(performance.motion(), performance.voice(), sample_rate)


def transcriber_for(path: Path, model: Path | None) -> Transcriber | None:
    """The transcriber of ``model`` (default: the shipped one) when ``path`` is a recording.

    None for any other input, without reading a model.
    """
    from synthesis.bundle import load_model_or_default
    from synthesis.io import RECORDING_SUFFIXES

    if path.suffix.lower() not in RECORDING_SUFFIXES:
        return None
    return load_model_or_default(model).require_transcriber()
