"""Laugh requests as JSON: laughlab's own format, the only one with segments, prosody and intensity.

.. code-block:: json

    {"phonemes": [{"label": "a", "duration": 0.15}, {"label": "silence", "duration": 0.2}],
     "prosody": {"rate": 100, "pitch": [220.0, 231.5], "energy": [0.01, 0.02]},
     "intensity": 0.8}

``prosody`` and ``intensity`` are optional. Unknown keys are refused, so that a misspelt
``"intesity"`` does not pass silently. Numbers are written with ``repr`` and read back exactly.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.io._common import RequestParts, quote, read_text
from synthesis.model import LaughRequest, Phoneme, Prosody, check_phoneme_count

MIN_RATE, MAX_RATE = 1.0, 1000.0
"""Prosody frame rates accepted (frames per second); laughlab's own is 100."""

_TOP_KEYS = frozenset({"phonemes", "prosody", "intensity"})
_PHONEME_KEYS = frozenset({"label", "duration"})
_PROSODY_KEYS = frozenset({"rate", "pitch", "energy"})


def read(path: Path) -> RequestParts:
    """Read a JSON laugh request (errors are not yet prefixed with ``path``)."""
    return parse(read_text(path))


def parse(text: str) -> RequestParts:
    """Parse the text of a JSON laugh request."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise SynthesisError(
            f"not valid JSON ({error.msg} at line {error.lineno} column {error.colno})"
        ) from None
    except (ValueError, RecursionError) as error:
        # Over-long integer literals raise ValueError, very deep nesting RecursionError.
        raise SynthesisError(f"not valid JSON ({type(error).__name__})") from None
    top = _object(data, "the top level", _TOP_KEYS)
    if "phonemes" not in top:
        raise SynthesisError('missing key "phonemes" (keys: ' + quote(sorted(top)) + ")")
    phonemes = _phonemes(top["phonemes"])
    prosody = None if top.get("prosody") is None else _prosody(top["prosody"])
    intensity = None if top.get("intensity") is None else _number(top["intensity"], "intensity")
    return RequestParts(phonemes, prosody, intensity)


def write(request: LaughRequest, path: Path) -> None:
    """Write ``request`` as JSON (its prosody too, if it has one)."""
    path.write_text(format_request(request), encoding="utf-8")


def format_request(request: LaughRequest) -> str:
    """The JSON text of ``request``: one phoneme per line, prosody arrays on one line each."""
    phonemes = ",\n    ".join(
        json.dumps({"label": p.label, "duration": p.duration}) for p in request.phonemes
    )
    lines = ["{", f'  "phonemes": [\n    {phonemes}\n  ],']
    if request.prosody is not None:
        prosody = request.prosody
        lines.append(
            f'  "prosody": {{"rate": {json.dumps(prosody.rate)},\n'
            f'    "pitch": {json.dumps(prosody.pitch.tolist())},\n'
            f'    "energy": {json.dumps(prosody.energy.tolist())}}},'
        )
    lines.append(f'  "intensity": {json.dumps(request.intensity)}')
    lines.append("}")
    return "\n".join(lines) + "\n"


def _object(value: Any, where: str, keys: frozenset[str]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise SynthesisError(f"{where} must be a JSON object, got {_kind(value)} ({quote(value)})")
    unknown = sorted(set(value) - keys)
    if unknown:
        raise SynthesisError(
            f"{where} has an unknown key ({quote(unknown[0])}); expected {', '.join(sorted(keys))}"
        )
    return value


def _phonemes(value: Any) -> tuple[Phoneme, ...]:
    if not isinstance(value, list):
        raise SynthesisError(f'"phonemes" must be a list, got {_kind(value)} ({quote(value)})')
    check_phoneme_count(len(value))
    phonemes = []
    for i, item in enumerate(value):
        where = f"phonemes[{i}]"
        entry = _object(item, where, _PHONEME_KEYS)
        for key in sorted(_PHONEME_KEYS - set(entry)):
            raise SynthesisError(f'{where} is missing "{key}" ({quote(entry)})')
        label = entry["label"]
        if not isinstance(label, str):
            raise SynthesisError(f"{where}.label must be a string, got {_kind(label)}")
        duration = _number(entry["duration"], f"{where}.duration")
        try:
            phonemes.append(Phoneme(label, duration))
        except SynthesisError as error:
            raise SynthesisError(f"{where}: {error}") from None
    return tuple(phonemes)


def _prosody(value: Any) -> Prosody:
    entry = _object(value, '"prosody"', _PROSODY_KEYS)
    for key in sorted(_PROSODY_KEYS - set(entry)):
        raise SynthesisError(f'"prosody" is missing "{key}"')
    rate = _number(entry["rate"], "prosody.rate")
    if not MIN_RATE <= rate <= MAX_RATE:
        # Absurd rates would make padding allocate without bound.
        raise SynthesisError(f"prosody.rate must be in {MIN_RATE:g}..{MAX_RATE:g} ({quote(rate)})")
    pitch = _numbers(entry["pitch"], "prosody.pitch")
    energy = _numbers(entry["energy"], "prosody.energy")
    try:
        return Prosody(rate, pitch, energy)
    except SynthesisError as error:
        raise SynthesisError(f"prosody: {error}") from None


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise SynthesisError(f"{where} must be a number, got {_kind(value)} ({quote(value)})")
    try:
        return float(value)
    except OverflowError:
        raise SynthesisError(f"{where} is too large ({quote(value)})") from None


def _numbers(value: Any, where: str) -> np.ndarray:
    if not isinstance(value, list):
        raise SynthesisError(f"{where} must be a list, got {_kind(value)} ({quote(value)})")
    return np.array([_number(v, f"{where}[{i}]") for i, v in enumerate(value)], dtype=np.float64)


def _kind(value: Any) -> str:
    names = {dict: "an object", list: "a list", str: "a string", bool: "a boolean"}
    if value is None:
        return "null"
    return names.get(type(value), "a number")
