"""Laugh recordings (``.wav``, ``.flac``) read as laugh requests, with their sound."""

from __future__ import annotations

import hashlib
from pathlib import Path

from synthesis.audio import read_audio
from synthesis.errors import SynthesisError
from synthesis.transcription.model import Transcriber
from synthesis.transcription.recording import (
    DEFAULT_INTENSITY,
    LaughRecording,
    check_recording,
    transcribe,
)

RECORDING_SUFFIXES = (".wav", ".flac")
"""Suffixes read as laugh recordings."""


def read_recording(
    path: str | Path,
    *,
    transcriber: Transcriber | None,
    intensity: float | None = None,
) -> LaughRecording:
    """Read a recording and the request that drives the agent's motion with it.

    A Praat TextGrid with the same stem beside the file (``laugh.wav`` → ``laugh.TextGrid``)
    gives the pseudo-phonemes; otherwise ``transcriber`` transcribes them. The prosody is always
    the recording's own, as Praat measures it.

    Raises
    ------
    SynthesisError
        Naming the file: missing, unreadable, not a sound, empty, silent, too short or too long,
        or no transcriber when one is needed.
    """
    path = Path(path)
    samples, rate = read_audio(path)
    try:
        check_recording(samples, rate)
    except SynthesisError as error:
        raise SynthesisError(f"{path}: {error}") from None
    chosen = DEFAULT_INTENSITY if intensity is None else intensity
    beside = _textgrid_beside(path)
    if beside is not None:
        from synthesis.io import read_request

        request = read_request(beside, wav=path, intensity=chosen)
    elif transcriber is None:
        raise SynthesisError(f"{path}: a recording needs a model with a transcriber to read it")
    else:
        request = transcribe(samples, rate, transcriber, intensity=chosen)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    return LaughRecording(request, samples, round(rate), path.name, digest)


def _textgrid_beside(path: Path) -> Path | None:
    for suffix in (".TextGrid", ".textgrid"):
        candidate = path.with_suffix(suffix)
        if candidate.is_file():
            return candidate
    return None
