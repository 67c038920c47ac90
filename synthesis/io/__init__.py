"""Reading and writing laugh requests (see ``docs/formats.md``).

Public API
----------
read_request
    A laugh request from a ``.TextGrid``, an HTK ``.lab``, a ``.json`` file or a Greta folder,
    with prosody from a recording (``wav=``) or from the file itself; or from a laugh
    recording (``.wav``, ``.flac``), transcribed unless a TextGrid with its stem lies beside it.
read_recording, RECORDING_SUFFIXES
    A laugh recording with its samples and its request (:class:`LaughRecording`).
write_request
    The same formats out, chosen by the path's suffix (a path without one is a Greta folder).

Every problem with an input file raises :class:`~synthesis.errors.SynthesisError` whose message
starts with the file's path: ``laugh.lab: segment 3 ('zz'): unknown pseudo-phoneme label ('zz')``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Literal

from synthesis.errors import SynthesisError, SynthesisWarning
from synthesis.io import greta, htk, json_request, textgrid
from synthesis.io._common import RequestParts, located
from synthesis.io.recording import RECORDING_SUFFIXES, read_recording
from synthesis.model import MAX_REQUEST_SECONDS, LaughRequest, Prosody, fit_prosody
from synthesis.transcription.model import Transcriber

__all__ = ["RECORDING_SUFFIXES", "read_recording", "read_request", "write_request"]

PROSODY_TOLERANCE = 0.5
"""Seconds of prosody that may be missing or left over: padded or trimmed with a warning."""

_READERS: dict[str, Callable[[Path], RequestParts]] = {
    ".json": json_request.read,
    ".lab": htk.read,
    ".textgrid": textgrid.read,
}
_FORMATS = ".TextGrid, .lab, .json, a Greta folder or a .wav/.flac recording"


def read_request(
    path: str | Path,
    *,
    wav: str | Path | None = None,
    intensity: float | None = None,
    transcriber: Transcriber | None = None,
) -> LaughRequest:
    """Read a laugh request; the format follows the suffix (a folder is a Greta laugh folder).

    Parameters
    ----------
    path : str or Path
        ``.TextGrid``/``.textgrid``, ``.lab``, ``.json``, or a folder.
    wav : str or Path, optional
        A recording (WAV, FLAC) whose prosody, measured by Praat, replaces the file's own.
    intensity : float, optional
        Overrides the file's intensity (default 0.8 when the file has none).
    transcriber : Transcriber, optional
        Transcribes a recording (``LaughModel.transcriber``); needed for a ``.wav``/``.flac``
        without a TextGrid beside it.

    Returns
    -------
    LaughRequest
        Prosody (if any) padded or trimmed to the segments' duration; a repair of up to 0.5 s
        warns with :class:`SynthesisWarning`.

    Raises
    ------
    SynthesisError
        For any problem with the inputs; the message starts with the offending file's path.
    """
    path = Path(path)
    if intensity is not None and not 0.0 <= intensity <= 1.0:
        raise SynthesisError(f"intensity={intensity!r} must be in [0, 1]")
    if path.suffix.lower() in RECORDING_SUFFIXES:
        if wav is not None:
            raise SynthesisError(f"{path}: a recording has its own prosody (wav={str(wav)!r})")
        return read_recording(path, transcriber=transcriber, intensity=intensity).request
    reader = _reader_for(path)
    with located(path):
        parts = reader(path)
        total = float(sum(p.duration for p in parts.phonemes))
        if total > MAX_REQUEST_SECONDS:
            raise SynthesisError(
                f"laugh request lasts {total:.1f} s, longer than {MAX_REQUEST_SECONDS:.0f} s"
            )
    prosody, source = parts.prosody, ""
    if wav is not None:
        from synthesis.prosody import prosody_from_file

        prosody, source = prosody_from_file(wav), f" (prosody measured in {wav})"
    with located(path):
        if prosody is not None:
            prosody = _fitted(prosody, total, path=path, source=source)
        chosen = intensity if intensity is not None else parts.intensity
        if chosen is None:
            return LaughRequest(parts.phonemes, prosody=prosody)
        return LaughRequest(parts.phonemes, prosody=prosody, intensity=chosen)


def write_request(
    request: LaughRequest,
    path: str | Path,
    *,
    textgrid_format: Literal["long", "short"] = "long",
) -> None:
    """Write ``request`` in the format its path's suffix names (no suffix: a Greta folder).

    ``.TextGrid`` files are Praat's long text form unless ``textgrid_format="short"``.

    Prosody is written where the format holds it (JSON, Greta); TextGrid and HTK hold segments
    only. Greta durations are whole 25 fps frames (see :mod:`synthesis.io.greta`).

    Raises
    ------
    SynthesisError
        For a suffix laughlab does not write. ``OSError`` if the file cannot be written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        json_request.write(request, path)
    elif suffix == ".lab":
        htk.write(request, path)
    elif suffix == ".textgrid":
        textgrid.write(request, path, form=textgrid_format)
    elif suffix == "" or path.is_dir():
        greta.write(request, path)
    else:
        raise SynthesisError(
            f"{path}: unknown laugh request format (suffix {suffix!r}); expected {_FORMATS}"
        )


def _reader_for(path: Path) -> Callable[[Path], RequestParts]:
    if path.is_dir():
        return greta.read
    suffix = path.suffix.lower()
    if suffix in _READERS:
        return _READERS[suffix]
    if not path.exists():
        raise SynthesisError(f"{path}: no such file or folder")
    raise SynthesisError(
        f"{path}: unknown laugh request format (suffix {suffix!r}); expected {_FORMATS}"
    )


def _fitted(prosody: Prosody, duration: float, *, path: Path, source: str) -> Prosody:
    try:
        fitted, note = fit_prosody(prosody, duration, tolerance=PROSODY_TOLERANCE)
    except SynthesisError as error:
        raise SynthesisError(f"{error}{source}") from None
    if note:
        # stacklevel 3 points the warning at read_request's caller.
        warnings.warn(f"{path}: {note}{source}", SynthesisWarning, stacklevel=3)
    return fitted
