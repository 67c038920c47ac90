"""Animation files: laughlab's own (.json, .npz) and exports to other engines.

Public API: write_animation, read_animation, EXPORT_SUFFIXES, ANIMATION_SUFFIXES.

=========  ==============================================  ============
suffix     format                                          read back
=========  ==============================================  ============
.json      laughlab animation (all channels)               yes
.npz       laughlab animation (all channels, float32)      yes
.fap       MPEG-4 FAP file as Greta reads it (face, head)  yes
.bap       MPEG-4 BAP file as Greta reads it (body)        yes
.bvh       BVH upper body for Blender / MotionBuilder      (bvhio)
.csv       ARKit 52 blendshapes, Live Link Face CSV        yes (captures)
=========  ==============================================  ============

``.fap`` and ``.bap`` are written at Greta's 25 frames/s; the others at the animation's rate.
A ``.csv`` read is a capture (an iPhone's Live Link Face export, or laughlab's own) turned into
FAPs and head and eye rotation through the inverse of the FAP → ARKit mapping.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from synthesis.errors import SynthesisError
from synthesis.formats.arkit import read_arkit_csv, write_arkit_csv
from synthesis.formats.bvh import write_bvh
from synthesis.formats.mpeg4 import read_bap, read_fap, write_bap, write_fap
from synthesis.formats.native import read_json, read_npz, write_json, write_npz
from synthesis.model import Animation

_WRITERS: dict[str, Callable[[Animation, Path], None]] = {
    ".json": write_json,
    ".npz": write_npz,
    ".fap": write_fap,
    ".bap": write_bap,
    ".bvh": write_bvh,
    ".csv": write_arkit_csv,
}
_READERS: dict[str, Callable[[Path], Animation]] = {
    ".json": read_json,
    ".npz": read_npz,
    ".fap": read_fap,
    ".bap": read_bap,
    ".csv": read_arkit_csv,
}
EXPORT_SUFFIXES = tuple(_WRITERS)
ANIMATION_SUFFIXES = tuple(_READERS)
"""Suffixes :func:`read_animation` reads (a ``.json`` only if it is a laughlab animation)."""


def write_animation(animation: Animation, path: str | Path) -> None:
    """Write ``animation`` in the format named by ``path``'s suffix (see the table above)."""
    path = Path(path)
    writer = _WRITERS.get(path.suffix.lower())
    if writer is None:
        raise SynthesisError(
            f"{path}: unknown animation format {path.suffix!r} "
            f"(use one of {', '.join(EXPORT_SUFFIXES)})"
        )
    writer(animation, path)


def read_animation(path: str | Path) -> Animation:
    """Read a ``.json``, ``.npz``, ``.fap``, ``.bap`` or Live Link Face ``.csv`` animation file."""
    path = Path(path)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise SynthesisError(f"{path}: cannot read animations from {path.suffix!r} files")
    if not path.is_file():
        raise SynthesisError(f"{path}: no such file")
    try:
        return reader(path)
    except SynthesisError as error:
        if str(error).startswith(str(path)):
            raise
        raise SynthesisError(f"{path}: {error}") from None
