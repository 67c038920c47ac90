"""MPEG-4 animation files as Greta reads and writes them: ``.fap`` (face) and ``.bap`` (body).

Both are text: a header ``2.1 <name> <fps> <frames>``, then per frame a mask line of 0/1 tokens
and a value line ``<frame> v v ...`` holding integers for the masked parameters only. The
conventions below are those of Greta's own files and of its reader
(``AnimationParametersFrameParser`` and ``AnimationParametersFrame.readFromString``):

- Mask token *k*, counting from 1, is parameter *k*: FAP *k* (Greta writes 69 tokens, FAPs
  1–69, its ``NUMFAPS = 70`` counting an unused index 0; 68 are read too) or BAP *k* (295
  tokens). Greta's ``AU Interpolation_1131.fap`` sets tokens 19–22, values ``626 626 133 133``:
  the four eyelid FAPs.
- Greta skips the header: its frame rate is always 25 frames/s and the frame count may be
  stale (``BAPFileWriter`` appends frames without rewriting it: ``25 1`` over 163 frames).
  laughlab therefore writes at 25 frames/s (resampling other rates) and reads the frames that
  are there, at the header's rate.
- The first value token is the frame number. Greta numbers frames from where the animation
  started, with gaps, and may change the mask from frame to frame; its player keeps each
  parameter at its last masked value (a frame overwrites only what it masks). Reading does the
  same: frame *n* is at time *n* / fps, parameters are 0 until first masked and are held through
  gaps and unmasked frames.

Face FAPs are in FAPU, head rotation (FAPs 48–50) and all BAPs in angle units of 1e-5 rad.
BAPs: only the joints laughlab drives are written, with Greta's numbers (:data:`BAP_CHANNELS`):
for the vertebrae and the skull base ``tilt`` is our pitch (bending forward), ``torsion`` our yaw
and ``roll`` our roll; for the clavicles ``abduct`` is our roll (raising the shoulder) and
``rotate`` our yaw (bringing it forward); for the arms (``shoulder``) flexion is our pitch, and
abduction and twisting are our roll and yaw, mirrored on the right (negative flexion and
abduction raise the arm forward and out, as in Greta's ``Salutation_1.bap``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import FAP_NAMES, HEAD_CHANNELS, channel_unit
from synthesis.model import MAX_REQUEST_SECONDS, Animation, Channel

ANGLE_UNIT = 1e-5
"""MPEG-4 angle unit (rad) for head FAPs and all BAPs."""
GRETA_FPS = 25.0
"""Greta's frame rate (``Constants.FRAME_PER_SECOND``); its reader ignores the header's."""
FAP_MASK_TOKENS = 69
"""Mask tokens Greta writes in a ``.fap`` line: FAPs 1..69 (69 is unused)."""
BAP_MASK_TOKENS = 295
"""Mask tokens of a ``.bap`` line: BAPs 1..295."""


def _vertebrae(joint: str, base: int) -> dict[str, tuple[int, float]]:
    """Greta numbers each vertebra's BAPs roll, torsion, tilt from ``base``."""
    return {f"{joint}.{axis}": (base + i, 1.0) for i, axis in enumerate(("roll", "yaw", "pitch"))}


BAP_CHANNELS: dict[str, tuple[int, float]] = {
    "l_sternoclavicular.roll": (24, 1.0),
    "r_sternoclavicular.roll": (25, 1.0),
    "l_sternoclavicular.yaw": (26, 1.0),
    "r_sternoclavicular.yaw": (27, 1.0),
    "l_acromioclavicular.roll": (28, 1.0),
    "r_acromioclavicular.roll": (29, 1.0),
    "l_acromioclavicular.yaw": (30, 1.0),
    "r_acromioclavicular.yaw": (31, 1.0),
    # Greta's Salutation_1.bap raises the right arm forward and out with negative flexion and
    # abduction; a hanging arm's end moves back with our pitch and to the agent's right with our
    # roll. The left arm is taken as the mirror image (signs not checked in Greta's renderer).
    "l_shoulder.pitch": (32, 1.0),
    "r_shoulder.pitch": (33, 1.0),
    "l_shoulder.roll": (34, 1.0),
    "r_shoulder.roll": (35, -1.0),
    "l_shoulder.yaw": (36, 1.0),
    "r_shoulder.yaw": (37, -1.0),
    **_vertebrae("skullbase", 48),
    **_vertebrae("vc4", 60),
    **_vertebrae("vt3", 78),
    **_vertebrae("vt6", 87),
    **_vertebrae("vt10", 99),
    **_vertebrae("vl2", 111),
}
"""Greta's BAP number for each body channel laughlab writes, and the sign from ours to Greta's."""


@dataclass(frozen=True, slots=True)
class ParameterFrames:
    """The frames of a FAP/BAP file as Greta's player sees them.

    Parameters
    ----------
    fps : float
        The header's frame rate.
    values : np.ndarray [shape=(T, P)]
        Parameter *p* + 1 at frame *t* (frame numbers from the file), held where unmasked.
    masked : np.ndarray [shape=(P,)]
        Which parameters any frame masks.
    """

    fps: float
    values: np.ndarray
    masked: np.ndarray


def resampled(animation: Animation, fps: float) -> Animation:
    """``animation`` at ``fps`` by linear interpolation in time (itself if already at ``fps``).

    Frame *i* of the result shows time *i* / ``fps``; the frames cover the same duration.
    """
    if animation.fps == fps:
        return animation
    count = int(np.ceil(animation.n_frames * fps / animation.fps - 1e-9))
    times = np.arange(count) / fps
    source = np.arange(animation.n_frames) / animation.fps
    values = np.zeros((count, len(animation.channels)))
    for column in range(values.shape[1]):
        values[:, column] = np.interp(times, source, animation.values[:, column])
    return Animation(fps, animation.channels, values)


def _frames_text(name: str, mask: np.ndarray, values: np.ndarray) -> str:
    """Header + mask/value line pairs; ``values`` has one column per mask token."""
    n_frames = values.shape[0]
    lines = [f"2.1 {name} {GRETA_FPS:g} {n_frames}"]
    mask_line = " ".join("1" if m else "0" for m in mask)
    columns = np.flatnonzero(mask)
    for i in range(n_frames):
        numbers = " ".join(str(int(v)) for v in values[i, columns])
        lines.extend([mask_line, f"{i} {numbers}".rstrip()])
    return "\n".join(lines) + "\n"


def write_fap(animation: Animation, path: Path, *, name: str = "laughlab") -> None:
    """Write the face FAPs and head rotation of ``animation`` as a Greta ``.fap`` file (25 fps)."""
    animation = resampled(animation, GRETA_FPS)
    values = np.zeros((animation.n_frames, FAP_MASK_TOKENS))
    mask = np.zeros(FAP_MASK_TOKENS, dtype=bool)
    for column, channel in enumerate(animation.channels):
        if channel.name not in FAP_NAMES:
            continue
        token = FAP_NAMES.index(channel.name)  # FAP k is token k, counting from 1
        scale = 1.0 / ANGLE_UNIT if channel.name in HEAD_CHANNELS else 1.0
        values[:, token] = animation.values[:, column] * scale
        mask[token] = True
    path.write_text(_frames_text(name, mask, np.round(values)), encoding="ascii")


def write_bap(animation: Animation, path: Path, *, name: str = "laughlab") -> None:
    """Write the body joints of ``animation`` that Greta knows as a ``.bap`` file (25 fps)."""
    animation = resampled(animation, GRETA_FPS)
    values = np.zeros((animation.n_frames, BAP_MASK_TOKENS))
    mask = np.zeros(BAP_MASK_TOKENS, dtype=bool)
    for column, channel in enumerate(animation.channels):
        if channel.name in BAP_CHANNELS:
            number, sign = BAP_CHANNELS[channel.name]
            values[:, number - 1] = sign * animation.values[:, column] / ANGLE_UNIT
            mask[number - 1] = True
    path.write_text(_frames_text(name, mask, np.round(values)), encoding="ascii")


def read_parameter_frames(path: Path, *, max_tokens: int) -> ParameterFrames:
    """Parse a FAP/BAP file as Greta's player sees it (see the module notes).

    Raises
    ------
    SynthesisError
        For a missing header, a mask line without its value line, tokens that are not 0/1,
        more than ``max_tokens`` mask tokens, a value count that disagrees with the mask, or
        frame numbers that are negative or beyond 10 minutes.
    """
    try:
        text = path.read_text(encoding="ascii")
    except (UnicodeDecodeError, OSError) as error:
        raise SynthesisError(f"{path}: not a text animation file ({error})") from None
    lines = [(n, line.split()) for n, line in enumerate(text.splitlines(), start=1)]
    lines = [(n, tokens) for n, tokens in lines if tokens]
    if not lines or len(lines[0][1]) < 4:
        raise SynthesisError(f"{path}: missing header '2.1 <name> <fps> <frames>'")
    fps = _header_fps(lines[0][1], path)
    pairs = lines[1:]
    if len(pairs) % 2:
        number, _ = pairs[-1]
        raise SynthesisError(f"{path}: line {number}: a mask line without its value line")
    frames = [_frame(pairs[i], pairs[i + 1], max_tokens, path) for i in range(0, len(pairs), 2)]
    limit = int(MAX_REQUEST_SECONDS * fps)
    for line, frame_number, _, _ in frames:
        if not 0 <= frame_number <= limit:
            raise SynthesisError(
                f"{path}: line {line}: frame number {frame_number} is outside 0..{limit} "
                f"(10 minutes at {fps:g} fps)"
            )
    return _held(fps, frames, max_tokens)


def _header_fps(header: list[str], path: Path) -> float:
    try:
        fps = float(header[-2])
    except ValueError:
        raise SynthesisError(f"{path}: bad header ({' '.join(header)!r})") from None
    if not 1.0 <= fps <= 1000.0:
        raise SynthesisError(f"{path}: header frame rate {header[-2]!r} must be in 1..1000")
    return fps


_Frame = tuple[int, int, np.ndarray, np.ndarray]
"""(line of the values, frame number, mask, values of the masked parameters)."""


def _frame(
    mask_line: tuple[int, list[str]], value_line: tuple[int, list[str]], limit: int, path: Path
) -> _Frame:
    mask_number, mask_tokens = mask_line
    value_number, value_tokens = value_line
    if len(mask_tokens) > limit or any(t not in {"0", "1"} for t in mask_tokens):
        raise SynthesisError(
            f"{path}: line {mask_number}: expected a mask of at most {limit} 0/1 tokens "
            f"({len(mask_tokens)} tokens, starting {' '.join(mask_tokens[:5])!r})"
        )
    mask = np.array([t == "1" for t in mask_tokens], dtype=bool)
    try:
        frame_number = int(value_tokens[0])
        values = np.array([float(v) for v in value_tokens[1:]])
    except ValueError:
        raise SynthesisError(
            f"{path}: line {value_number}: expected '<frame> <values>' as numbers "
            f"(starts {' '.join(value_tokens[:3])!r})"
        ) from None
    if values.size != mask.sum() or not np.isfinite(values).all():
        raise SynthesisError(
            f"{path}: line {value_number}: frame {frame_number} has {values.size} finite "
            f"values for the {int(mask.sum())} parameters its mask sets"
        )
    return value_number, frame_number, mask, values


def _held(fps: float, frames: list[_Frame], size: int) -> ParameterFrames:
    """Greta's playback: frames in frame-number order, each overwriting what it masks."""
    last = max((number for _, number, _, _ in frames), default=-1)
    values = np.zeros((last + 1, size))
    masked = np.zeros(size, dtype=bool)
    state = np.zeros(size)
    position = 0
    # A stable sort: frames with the same number blend in file order, as in Greta's list.
    for _, number, mask, numbers in sorted(frames, key=lambda frame: frame[1]):
        values[position:number] = state
        state[np.flatnonzero(mask)] = numbers
        masked[: mask.size] |= mask
        values[number] = state
        position = number + 1
    return ParameterFrames(fps, values, masked)


def read_fap(path: Path) -> Animation:
    """Read a ``.fap`` file: FAP channels in FAPU, head rotation in radians."""
    frames = read_parameter_frames(path, max_tokens=FAP_MASK_TOKENS)
    channels, columns = [], []
    for token in np.flatnonzero(frames.masked):
        if token >= len(FAP_NAMES):  # FAP 69 has no meaning
            continue
        name = FAP_NAMES[token]
        scale = ANGLE_UNIT if name in HEAD_CHANNELS else 1.0
        channels.append(Channel(name, channel_unit(name)))
        columns.append(frames.values[:, token] * scale)
    return _animation(frames, channels, columns)


def read_bap(path: Path) -> Animation:
    """Read the joints laughlab knows (:data:`BAP_CHANNELS`) from a ``.bap`` file, in radians.

    Greta's other BAPs (legs, elbows, hands, the other vertebrae) are skipped.
    """
    frames = read_parameter_frames(path, max_tokens=BAP_MASK_TOKENS)
    channels, columns = [], []
    for name, (number, sign) in BAP_CHANNELS.items():
        if number <= frames.masked.size and frames.masked[number - 1]:
            channels.append(Channel(name, "rad"))
            columns.append(sign * frames.values[:, number - 1] * ANGLE_UNIT)
    return _animation(frames, channels, columns)


def _animation(frames: ParameterFrames, channels: list[Channel], columns: list) -> Animation:
    n_frames = frames.values.shape[0]
    values = np.column_stack(columns) if columns else np.zeros((n_frames, 0))
    return Animation(frames.fps, tuple(channels), values)
