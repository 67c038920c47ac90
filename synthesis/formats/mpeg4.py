"""MPEG-4 animation files as Greta reads and writes them: ``.fap`` (face) and ``.bap`` (body).

Both are text: a header ``2.1 <name> <fps> <frames>``, then per frame a mask line of 0/1 tokens
and a value line ``<frame> v v ...`` holding integers for the masked parameters only.

- FAP: 69 mask tokens as Greta writes them (token 0 is Greta's unused null FAP, then FAPs
  1–68; files with 68 tokens are read too). Face FAPs are written in FAPU, head rotation
  (FAPs 48–50) in angle units of 1e-5 rad.
- BAP: 295 mask tokens for BAPs 1–295, values in 1e-5 rad. Only the joints laughlab drives are
  written, with Greta's indices (``BAP_INDEX``): ``tilt`` is our pitch (bending forward),
  ``torsion`` our yaw, ``roll`` our roll; for the clavicles ``abduct`` is our roll (raising the
  shoulder) and ``rotate`` our yaw (bringing it forward).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import FAP_NAMES, HEAD_CHANNELS, channel_unit
from synthesis.model import Animation, Channel

ANGLE_UNIT = 1e-5
"""MPEG-4 angle unit (rad) for head FAPs and all BAPs."""
FAP_MASK_TOKENS = 69
BAP_MASK_TOKENS = 295

BAP_INDEX: dict[str, int] = {
    "l_sternoclavicular.roll": 24,
    "r_sternoclavicular.roll": 25,
    "l_sternoclavicular.yaw": 26,
    "r_sternoclavicular.yaw": 27,
    "l_acromioclavicular.roll": 28,
    "r_acromioclavicular.roll": 29,
    "l_acromioclavicular.yaw": 30,
    "r_acromioclavicular.yaw": 31,
    "skullbase.roll": 48,
    "skullbase.yaw": 49,
    "skullbase.pitch": 50,
    **{
        f"{joint}.{axis}": base + i
        for joint, base in (("vt3", 78), ("vt6", 87), ("vt10", 99), ("vl2", 111))
        for i, axis in enumerate(("roll", "yaw", "pitch"))
    },
}
"""Greta's BAP number for each body channel laughlab writes."""


def _frames_text(name: str, fps: float, mask: np.ndarray, values: np.ndarray, offset: int) -> str:
    """Header + mask/value line pairs; ``mask`` has one token per file parameter."""
    n_frames = values.shape[0]
    lines = [f"2.1 {name} {fps:g} {n_frames}"]
    mask_line = " ".join("1" if m else "0" for m in mask)
    columns = np.flatnonzero(mask) - offset
    for i in range(n_frames):
        numbers = " ".join(str(int(v)) for v in values[i, columns])
        lines.extend([mask_line, f"{i} {numbers}"])
    return "\n".join(lines) + "\n"


def write_fap(animation: Animation, path: Path, *, name: str = "laughlab") -> None:
    """Write the face FAPs and head rotation of ``animation`` as a Greta ``.fap`` file."""
    values = np.zeros((animation.n_frames, 69))
    mask = np.zeros(FAP_MASK_TOKENS, dtype=bool)
    for column, channel in enumerate(animation.channels):
        if channel.name not in FAP_NAMES:
            continue
        number = FAP_NAMES.index(channel.name) + 1
        scale = 1.0 / ANGLE_UNIT if channel.name in HEAD_CHANNELS else 1.0
        values[:, number] = animation.values[:, column] * scale
        mask[number] = True
    path.write_text(_frames_text(name, animation.fps, mask, np.round(values), 0), encoding="ascii")


def write_bap(animation: Animation, path: Path, *, name: str = "laughlab") -> None:
    """Write the body joints of ``animation`` that Greta knows as a ``.bap`` file."""
    values = np.zeros((animation.n_frames, BAP_MASK_TOKENS + 1))
    mask = np.zeros(BAP_MASK_TOKENS, dtype=bool)
    for column, channel in enumerate(animation.channels):
        number = BAP_INDEX.get(channel.name)
        if number is not None:
            values[:, number] = animation.values[:, column] / ANGLE_UNIT
            mask[number - 1] = True
    text = _frames_text(name, animation.fps, mask, np.round(values), -1)
    path.write_text(text, encoding="ascii")


def _read_frames(path: Path, mask_sizes: tuple[int, ...]) -> tuple[float, np.ndarray, np.ndarray]:
    """Parse a FAP/BAP text file → (fps, mask [P], values [T, P]) with P the mask length."""
    try:
        lines = [line.split() for line in path.read_text(encoding="ascii").splitlines()]
    except (UnicodeDecodeError, OSError) as error:
        raise SynthesisError(f"{path}: not a text animation file ({error})") from None
    lines = [line for line in lines if line]
    if not lines or len(lines[0]) < 4:
        raise SynthesisError(f"{path}: missing header '2.1 <name> <fps> <frames>'")
    try:
        fps, n_frames = float(lines[0][-2]), int(lines[0][-1])
    except ValueError:
        raise SynthesisError(f"{path}: bad header ({' '.join(lines[0])!r})") from None
    if len(lines) != 1 + 2 * n_frames:
        raise SynthesisError(
            f"{path}: header says {n_frames} frames, file has {(len(lines) - 1) / 2:g}"
        )
    if len(lines[1]) not in mask_sizes:
        raise SynthesisError(f"{path}: mask line has {len(lines[1])} tokens, expected {mask_sizes}")
    mask = np.array([t == "1" for t in lines[1]])
    values = np.zeros((n_frames, mask.size))
    for i in range(n_frames):
        numbers = lines[2 + 2 * i][1:]
        if lines[1 + 2 * i] != lines[1] or len(numbers) != mask.sum():
            raise SynthesisError(f"{path}: frame {i} does not match the mask")
        values[i, mask] = [float(v) for v in numbers]
    return fps, mask, values


def read_fap(path: Path) -> Animation:
    """Read a ``.fap`` file back: FAP channels in FAPU, head rotation in radians."""
    fps, mask, values = _read_frames(path, (68, FAP_MASK_TOKENS))
    first = 1 if mask.size == FAP_MASK_TOKENS else 0
    channels, columns = [], []
    for token in np.flatnonzero(mask):
        number = token + 1 - first
        if number < 1:
            continue
        name = FAP_NAMES[number - 1]
        scale = ANGLE_UNIT if name in HEAD_CHANNELS else 1.0
        channels.append(Channel(name, channel_unit(name)))
        columns.append(values[:, token] * scale)
    return Animation(fps, tuple(channels), np.column_stack(columns) if columns else values[:, :0])


def read_bap(path: Path) -> Animation:
    """Read the joints laughlab writes from a ``.bap`` file (radians)."""
    fps, mask, values = _read_frames(path, (BAP_MASK_TOKENS, BAP_MASK_TOKENS + 1))
    first = 1 if mask.size == BAP_MASK_TOKENS else 0
    names = {number: name for name, number in BAP_INDEX.items()}
    channels, columns = [], []
    for token in np.flatnonzero(mask):
        name = names.get(int(token) + first)
        if name is not None:
            channels.append(Channel(name, "rad"))
            columns.append(values[:, token] * ANGLE_UNIT)
    return Animation(fps, tuple(channels), np.column_stack(columns) if columns else values[:, :0])
