"""What ``render`` and ``play`` accept: an animation file, or a laugh request to synthesize."""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.errors import CommandError
from synthesis.model import Animation, LaughRequest

ANIMATION_SUFFIXES = (".npz",)
"""Suffixes that are always animation files; a ``.json`` is one if it says so."""


@dataclass(frozen=True, slots=True)
class Performance:
    """An animation and, when it came from a laugh request, that request (for its sound)."""

    animation: Animation
    request: LaughRequest | None


def _is_animation_json(path: Path) -> bool:
    with path.open("rb") as handle:
        head = handle.read(4096)
    return b'"channels"' in head or b"laughlab-animation" in head


def read_animation_file(path: Path) -> Animation:
    """Read a ``.json``/``.npz`` animation written by ``laughlab synth``."""
    try:
        formats = importlib.import_module("synthesis.formats")
        reader = formats.read_animation
    except (ImportError, AttributeError):
        from synthesis.formats import native

        return native.read_npz(path) if path.suffix.lower() == ".npz" else native.read_json(path)
    animation: Animation = reader(path)
    return animation


def load_performance(path: Path) -> Performance:
    """The animation to show for ``path``: read directly, or synthesized from a laugh request.

    Raises
    ------
    CommandError
        If ``path`` is missing, or is a laugh request while no synthesizer is installed.
    """
    if not path.exists():
        raise CommandError(f"{path}: no such file or folder")
    suffix = path.suffix.lower()
    if suffix in ANIMATION_SUFFIXES or (suffix == ".json" and _is_animation_json(path)):
        return Performance(read_animation_file(path), None)
    from synthesis.io import read_request

    request = read_request(path)
    try:
        realize = importlib.import_module("synthesis.realize").realize
    except (ImportError, AttributeError):
        raise CommandError(
            f"{path}: is a laugh request, but the synthesizer (synthesis.realize) is not "
            "available; render an animation file written by 'laughlab synth' instead"
        ) from None
    return Performance(realize(request), request)


def laugh_sound(performance: Performance, *, sample_rate: int = 44100) -> np.ndarray | None:
    """The laugh's sound (mono float samples, t = 0 at frame 0), or ``None`` without a request."""
    if performance.request is None:
        return None
    from synthesis.voice import synthesize_laugh

    return synthesize_laugh(performance.request, sample_rate=sample_rate, seed=0)
