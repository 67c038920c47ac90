"""What every laugh request reader shares: reading text safely, numbers, and error locations."""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.model import Phoneme, Prosody

MAX_FILE_BYTES = 64 * 1024 * 1024
"""Largest request file read (a 10-minute request with 100 Hz prosody is ~2 MB of text)."""

_UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")


@dataclass(frozen=True, slots=True)
class RequestParts:
    """What a file holds before the request is assembled (prosody fitted, intensity chosen)."""

    phonemes: tuple[Phoneme, ...]
    prosody: Prosody | None = None
    intensity: float | None = None


@contextmanager
def located(path: Path) -> Iterator[None]:
    """Prefix any :class:`SynthesisError` raised inside with ``path`` (once)."""
    try:
        yield
    except SynthesisError as error:
        message = str(error)
        # Errors about a file inside a Greta folder already name that file.
        if message.startswith((f"{path}: ", f"{path}{os.sep}")):
            raise
        raise SynthesisError(f"{path}: {message}") from None


def quote(value: object, *, limit: int = 40) -> str:
    """``repr(value)``, shortened so that one bad value cannot flood the one-line error."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def read_text(path: Path) -> str:
    """The text of a request file, refusing missing, empty, huge and binary files.

    UTF-8 (with or without BOM) is expected; UTF-16 with a BOM is accepted because Praat writes
    TextGrids with non-ASCII labels that way.
    """
    if not path.exists():
        raise SynthesisError(f"{path}: no such file")
    if not path.is_file():
        raise SynthesisError(f"{path}: not a regular file")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise SynthesisError(f"{path}: file too large ({size} bytes)")
        data = path.read_bytes()
    except OSError as error:
        raise SynthesisError(f"{path}: cannot read ({error.strerror or error})") from None
    return decode_text(data, path)


def decode_text(data: bytes, path: Path) -> str:
    """Decode a request file's bytes; binary or empty content raises :class:`SynthesisError`."""
    encoding = "utf-16" if data.startswith(_UTF16_BOMS) else "utf-8-sig"
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as error:
        byte = data[error.start]
        raise SynthesisError(
            f"{path}: not a text file (byte 0x{byte:02x} at offset {error.start} is not "
            f"{encoding.upper().removesuffix('-SIG')})"
        ) from None
    nul = text.find("\x00")
    if nul >= 0:
        raise SynthesisError(f"{path}: not a text file (NUL character at offset {nul})")
    if not text.strip():
        raise SynthesisError(f"{path}: the file is empty ({len(data)} bytes)")
    return text


def parse_number(token: str, *, what: str) -> float:
    """A finite float from ``token``, or an error naming ``what`` and quoting the token."""
    try:
        value = float(token)
    except ValueError:
        raise SynthesisError(f"{what} is not a number ({quote(token)})") from None
    if not math.isfinite(value):
        raise SynthesisError(f"{what} is not finite ({quote(token)})")
    return value


def parse_integer(token: str, *, what: str) -> int:
    """An integer from ``token`` (digits with an optional sign), or an error quoting it."""
    stripped = token.lstrip("+-")
    if not stripped.isdigit() or not stripped.isascii() or len(stripped) > 18:
        raise SynthesisError(f"{what} is not an integer ({quote(token)})")
    return int(token)


def rounded_boundaries(boundaries: np.ndarray, units_per_second: float) -> np.ndarray:
    """Phoneme boundaries in whole time units, each at least one unit after the previous.

    Rounding boundaries rather than durations keeps the segments contiguous and the total
    within half a unit; raising a boundary that collapsed onto its predecessor keeps every
    phoneme, however short, readable again.
    """
    ticks = np.rint(np.asarray(boundaries) * units_per_second).astype(np.int64)
    steps = np.arange(ticks.size)
    return np.maximum.accumulate(ticks - steps) + steps
