"""ARKit blendshapes as Live Link Face CSV (Unreal MetaHumans, Unity, Blender add-ons), both ways.

52 blendshapes in [0, 1] plus head and eye rotations, one row per frame. The layout is that of
an iPhone's Live Link Face export: a header ``Timecode,BlendShapeCount,`` and the 61 columns of
:data:`COLUMNS`, then rows ``HH:MM:SS:FF.mmm,61,<61 numbers>`` where ``FF`` is the frame within
the second (00 to fps − 1, one more on every row, wrapping at the second) and ``.mmm`` a fraction
of a frame (a real recording: ``00:32:09:07.867``, ``00:32:09:08.868``). Consumers match
columns by name.

FAP → blendshape (:data:`MAPPING`) is linear and clipped: each blendshape is the mean of its
source FAPs (with signs) divided by ``full scale``, the FAP value that drives it to 1 (an
amplitude a laugh reaches: the jaw of a wide-open laugh, the lip corners of a broad smile). Left
and right are the face's own, in both MPEG-4 and ARKit. Head rotation is in radians with ARKit's
signs (pitch up positive, so the FAP pitch is negated). Eye rotations are in radians; in a real
recording ``LeftEyePitch`` rises with ``EyeLookDownLeft`` and ``LeftEyeYaw`` with
``EyeLookInLeft`` (the gaze turning to the face's right), so pitch keeps the eyeball FAP's sign
(down positive) and yaw is negated (the FAP's is to the face's left).

Reading (:func:`read_arkit_csv`) inverts the mapping: each FAP is the sum, over the blendshapes
it drives, of sign × value × full scale, which gives back what was written wherever a FAP drives
only one of a pair of opposite shapes at a time (smile or frown). Blendshapes outside the
mapping (``MouthClose``, ``NoseSneerLeft``, ...) have no FAP and are not read.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import FAP_NAMES, channel_unit
from synthesis.model import MAX_REQUEST_SECONDS, Animation, Channel

BLENDSHAPES = [
    "EyeBlinkLeft",
    "EyeLookDownLeft",
    "EyeLookInLeft",
    "EyeLookOutLeft",
    "EyeLookUpLeft",
    "EyeSquintLeft",
    "EyeWideLeft",
    "EyeBlinkRight",
    "EyeLookDownRight",
    "EyeLookInRight",
    "EyeLookOutRight",
    "EyeLookUpRight",
    "EyeSquintRight",
    "EyeWideRight",
    "JawForward",
    "JawRight",
    "JawLeft",
    "JawOpen",
    "MouthClose",
    "MouthFunnel",
    "MouthPucker",
    "MouthRight",
    "MouthLeft",
    "MouthSmileLeft",
    "MouthSmileRight",
    "MouthFrownLeft",
    "MouthFrownRight",
    "MouthDimpleLeft",
    "MouthDimpleRight",
    "MouthStretchLeft",
    "MouthStretchRight",
    "MouthRollLower",
    "MouthRollUpper",
    "MouthShrugLower",
    "MouthShrugUpper",
    "MouthPressLeft",
    "MouthPressRight",
    "MouthLowerDownLeft",
    "MouthLowerDownRight",
    "MouthUpperUpLeft",
    "MouthUpperUpRight",
    "BrowDownLeft",
    "BrowDownRight",
    "BrowInnerUp",
    "BrowOuterUpLeft",
    "BrowOuterUpRight",
    "CheekPuff",
    "CheekSquintLeft",
    "CheekSquintRight",
    "NoseSneerLeft",
    "NoseSneerRight",
    "TongueOut",
]
ROTATIONS = [
    "HeadYaw",
    "HeadPitch",
    "HeadRoll",
    "LeftEyeYaw",
    "LeftEyePitch",
    "LeftEyeRoll",
    "RightEyeYaw",
    "RightEyePitch",
    "RightEyeRoll",
]
COLUMNS = (*BLENDSHAPES, *ROTATIONS)

# blendshape: ((FAP channel, sign), ...) averaged, then divided by the full-scale value.
MAPPING: dict[str, tuple[tuple[tuple[str, float], ...], float]] = {
    "JawOpen": ((("open_jaw", 1.0),), 700.0),
    "JawForward": ((("thrust_jaw", 1.0),), 200.0),
    "MouthSmileLeft": ((("raise_l_cornerlip", 1.0), ("raise_l_cornerlip_o", 1.0)), 220.0),
    "MouthSmileRight": ((("raise_r_cornerlip", 1.0), ("raise_r_cornerlip_o", 1.0)), 220.0),
    "MouthFrownLeft": ((("raise_l_cornerlip", -1.0),), 150.0),
    "MouthFrownRight": ((("raise_r_cornerlip", -1.0),), 150.0),
    "MouthStretchLeft": ((("stretch_l_cornerlip", 1.0), ("stretch_l_cornerlip_o", 1.0)), 180.0),
    "MouthStretchRight": ((("stretch_r_cornerlip", 1.0), ("stretch_r_cornerlip_o", 1.0)), 180.0),
    "MouthPucker": ((("stretch_l_cornerlip", -1.0), ("stretch_r_cornerlip", -1.0)), 120.0),
    "MouthFunnel": ((("stretch_l_cornerlip_o", -1.0), ("stretch_r_cornerlip_o", -1.0)), 140.0),
    "MouthUpperUpLeft": ((("lower_t_lip_lm", -1.0), ("lower_t_lip_lm_o", -1.0)), 150.0),
    "MouthUpperUpRight": ((("lower_t_lip_rm", -1.0), ("lower_t_lip_rm_o", -1.0)), 150.0),
    "MouthLowerDownLeft": ((("raise_b_lip_lm", -1.0), ("raise_b_lip_lm_o", -1.0)), 250.0),
    "MouthLowerDownRight": ((("raise_b_lip_rm", -1.0), ("raise_b_lip_rm_o", -1.0)), 250.0),
    "MouthShrugLower": ((("depress_chin", 1.0),), 150.0),
    "BrowInnerUp": ((("raise_l_i_eyebrow", 1.0), ("raise_r_i_eyebrow", 1.0)), 150.0),
    "BrowOuterUpLeft": ((("raise_l_o_eyebrow", 1.0),), 150.0),
    "BrowOuterUpRight": ((("raise_r_o_eyebrow", 1.0),), 150.0),
    "BrowDownLeft": ((("raise_l_i_eyebrow", -1.0), ("squeeze_l_eyebrow", 1.0)), 120.0),
    "BrowDownRight": ((("raise_r_i_eyebrow", -1.0), ("squeeze_r_eyebrow", 1.0)), 120.0),
    "CheekSquintLeft": ((("lift_l_cheek", 1.0),), 200.0),
    "CheekSquintRight": ((("lift_r_cheek", 1.0),), 200.0),
    "EyeBlinkLeft": ((("close_t_l_eyelid", 1.0),), 1024.0),
    "EyeBlinkRight": ((("close_t_r_eyelid", 1.0),), 1024.0),
    "EyeSquintLeft": ((("close_b_l_eyelid", 1.0),), 400.0),
    "EyeSquintRight": ((("close_b_r_eyelid", 1.0),), 400.0),
}
"""Which FAPs drive each blendshape, and the FAP value (FAPU) that drives it to 1."""

EYE_ANGLE_UNIT = 1e-5
"""Radians per unit of the eyeball FAPs 23–26 (MPEG-4's angle unit)."""

ROTATION_SOURCES: dict[str, tuple[str, float]] = {
    "HeadYaw": ("head_yaw", 1.0),
    "HeadPitch": ("head_pitch", -1.0),
    "HeadRoll": ("head_roll", 1.0),
    "LeftEyeYaw": ("yaw_l_eyeball", -EYE_ANGLE_UNIT),
    "LeftEyePitch": ("pitch_l_eyeball", EYE_ANGLE_UNIT),
    "RightEyeYaw": ("yaw_r_eyeball", -EYE_ANGLE_UNIT),
    "RightEyePitch": ("pitch_r_eyeball", EYE_ANGLE_UNIT),
}
"""Rotation column → (channel, factor): the column's radians are factor × the channel's value."""


def blendshapes(animation: Animation) -> np.ndarray:
    """Blendshape and rotation values [shape=(T, 61)] in :data:`COLUMNS` order."""
    out = np.zeros((animation.n_frames, len(COLUMNS)))
    names = set(animation.names)
    for shape, (sources, full_scale) in MAPPING.items():
        present = [(n, s) for n, s in sources if n in names]
        if present:
            mean = sum(animation.column(n) * s for n, s in present) / len(present)
            out[:, COLUMNS.index(shape)] = np.clip(mean / full_scale, 0.0, 1.0)
    for column, (channel, scale) in ROTATION_SOURCES.items():
        if channel in names:
            out[:, COLUMNS.index(column)] = scale * animation.column(channel)
    return out


def fap_values(values: np.ndarray, columns: list[str]) -> tuple[tuple[str, ...], np.ndarray]:
    """The inverse of :func:`blendshapes`: FAP channels from blendshape and rotation columns.

    Parameters
    ----------
    values : np.ndarray [shape=(T, K)]
        One column per name in ``columns`` (any order, any subset of :data:`COLUMNS`).
    columns : list of str

    Returns
    -------
    names : tuple of str
        The FAP channels the given columns drive, in MPEG-4 order.
    faps : np.ndarray [shape=(T, len(names))]
        FAPU, and radians for the head rotation.
    """
    sums: dict[str, np.ndarray] = {}
    for shape, (sources, full_scale) in MAPPING.items():
        if shape in columns:
            column = values[:, columns.index(shape)]
            for channel, sign in sources:
                sums[channel] = sums.get(channel, 0.0) + sign * full_scale * column
    for rotation, (channel, scale) in ROTATION_SOURCES.items():
        if rotation in columns:
            sums[channel] = sums.get(channel, 0.0) + values[:, columns.index(rotation)] / scale
    names = tuple(n for n in FAP_NAMES if n in sums)
    faps = np.column_stack([sums[n] for n in names]) if names else np.zeros((len(values), 0))
    return names, faps


def timecode(frame: float, fps: float) -> str:
    """Live Link Face's ``HH:MM:SS:FF.mmm`` for ``frame`` frames after 00:00:00:00.

    Seconds hold ``round(fps)`` frames, as timecode counts them (a 29.97 fps recording counts
    30 a second); ``.mmm`` is the fraction of a frame, in thousandths.
    """
    per_second = max(1, round(fps))
    whole, thousandths = divmod(round(frame * 1000), 1000)
    seconds, within = divmod(int(whole), per_second)
    minutes, secs = divmod(seconds, 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours:02d}:{minutes:02d}:{secs:02d}:{within:02d}.{thousandths:03d}"


def write_arkit_csv(animation: Animation, path: Path, *, start: float = 0.0) -> None:
    """Write ``animation`` as a Live Link Face CSV; row *i* is at frame ``start`` + *i*.

    ``start`` counts frames (at the animation's rate) from 00:00:00:00, with a fraction for a
    start between frames; laughlab's own exports start at 0.
    """
    values = blendshapes(animation)
    with path.open("w", encoding="ascii", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["Timecode", "BlendShapeCount", *COLUMNS])
        for i, row in enumerate(values):
            writer.writerow(
                [timecode(start + i, animation.fps), len(COLUMNS), *(f"{v:.10f}" for v in row)]
            )


FRAME_RATES = (24, 25, 30, 48, 50, 60, 72, 90, 100, 120)
"""Frame rates a capture's timecodes are tried at (Live Link Face records at 30 or 60)."""

_TIMECODE = re.compile(r"(\d{2,}):(\d{2}):(\d{2})[:;](\d{2,3})(?:\.(\d{1,6}))?")

_Stamp = tuple[int, int, float]
"""A timecode as (whole seconds, frame within the second, fraction of a frame)."""


def read_arkit_csv(path: Path, *, fps: float | None = None) -> Animation:
    """Read a Live Link Face CSV capture as an animation of FAPs, head and eye rotation.

    The frame rate comes from the timecodes: ``FF`` counts frames within each second, so it is
    the one of :data:`FRAME_RATES` (above every ``FF`` seen) at which consecutive rows are one
    frame apart most often (``fps`` overrides it). Each row sits at its timecode, ``FF.mmm``
    frames into its second; frame 0 is the first row, and the frames that follow are sampled on
    the timecode clock at that rate (linear interpolation: a phone whose clock runs slightly
    slow, a dropped frame, or a repeated timecode, which keeps its last row).

    Raises
    ------
    SynthesisError
        For a file without the ``Timecode`` and blendshape columns, a bad timecode or number
        (naming its line), timecodes that go backwards, or a capture longer than 10 minutes.
    """
    header, rows = _csv_rows(path)
    columns = [name for name in header[2:] if name in COLUMNS]
    if not columns:
        raise SynthesisError(
            f"{path}: no ARKit blendshape columns (header starts {','.join(header[:4])!r})"
        )
    indices = [header.index(name) for name in columns]
    stamps = [_timecode(row[0], line, path) for line, row in rows]
    values = np.array([_numbers(row, indices, line, path) for line, row in rows])
    rate = float(fps) if fps is not None else capture_rate(stamps)
    positions = _positions(stamps, rate, rows, path)
    names, faps = fap_values(_on_frames(positions, values), columns)
    channels = tuple(Channel(n, channel_unit(n)) for n in names)
    return Animation(rate, channels, faps)


def capture_rate(stamps: list[_Stamp]) -> float:
    """The frame rate of a capture's timecodes (see :func:`read_arkit_csv`)."""
    highest = max(frame for _, frame, _ in stamps)
    candidates = [rate for rate in FRAME_RATES if rate > highest] or [highest + 1]
    seconds = np.array([s for s, _, _ in stamps])
    within = np.array([f for _, f, _ in stamps])

    def single_steps(rate: int) -> int:
        return int(np.sum(np.diff(seconds * rate + within) == 1))

    return float(max(candidates, key=single_steps))  # the first (smallest) of equals wins


def _csv_rows(path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    try:
        with path.open(encoding="utf-8-sig", newline="") as handle:
            lines = list(csv.reader(handle))
    except (UnicodeDecodeError, OSError, csv.Error) as error:
        raise SynthesisError(f"{path}: not a readable CSV file ({error})") from None
    numbered = [(n, row) for n, row in enumerate(lines, start=1) if any(c.strip() for c in row)]
    if not numbered or [c.strip() for c in numbered[0][1][:2]] != ["Timecode", "BlendShapeCount"]:
        start = ",".join(numbered[0][1][:3]) if numbered else ""
        raise SynthesisError(
            f"{path}: not a Live Link Face CSV (expected a header 'Timecode,BlendShapeCount,...', "
            f"found {start!r})"
        )
    if len(numbered) < 2:
        raise SynthesisError(f"{path}: the capture has no frames (only a header)")
    return [c.strip() for c in numbered[0][1]], numbered[1:]


def _timecode(text: str, line: int, path: Path) -> _Stamp:
    match = _TIMECODE.fullmatch(text.strip())
    if match is None or int(match.group(2)) > 59 or int(match.group(3)) > 59:
        raise SynthesisError(f"{path}: line {line}: timecode {text!r} is not HH:MM:SS:FF.mmm")
    hours, minutes, seconds, frame = (int(match.group(i)) for i in range(1, 5))
    digits = match.group(5) or "0"
    return (hours * 60 + minutes) * 60 + seconds, frame, int(digits) / 10 ** len(digits)


def _numbers(row: list[str], indices: list[int], line: int, path: Path) -> list[float]:
    try:
        values = [float(row[i]) for i in indices]
    except (IndexError, ValueError):
        raise SynthesisError(
            f"{path}: line {line}: expected {max(indices) + 1} comma-separated columns of "
            f"numbers ({len(row)} columns, starting {','.join(row[:3])!r})"
        ) from None
    if not np.isfinite(values).all():
        raise SynthesisError(f"{path}: line {line}: a value is not finite")
    return values


def _positions(
    stamps: list[_Stamp], rate: float, rows: list[tuple[int, list[str]]], path: Path
) -> np.ndarray:
    """Each row's time in frames after the first row's, from its timecode."""
    per_second = round(rate)
    positions = np.array([s * per_second + f + fraction for s, f, fraction in stamps])
    backwards = np.flatnonzero(np.diff(positions) < 0)
    if backwards.size:
        line, row = rows[int(backwards[0]) + 1]
        raise SynthesisError(
            f"{path}: line {line}: timecode {row[0]!r} is before the previous row's"
        )
    positions = positions - positions[0]
    if positions[-1] > MAX_REQUEST_SECONDS * rate:
        raise SynthesisError(
            f"{path}: the capture lasts {positions[-1] / rate:.1f} s, longer than "
            f"{MAX_REQUEST_SECONDS:.0f} s"
        )
    return positions


def _on_frames(positions: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Rows sampled at frames 0, 1, 2, ... of the timecode clock (a repeat keeps its last row)."""
    last = np.r_[positions[1:] != positions[:-1], True]
    positions, values = positions[last], values[last]
    frames = np.arange(int(np.floor(positions[-1] + 1e-6)) + 1)
    if frames.size == positions.size and np.allclose(frames, positions, atol=1e-6):
        return values
    out = np.empty((frames.size, values.shape[1]))
    for column in range(values.shape[1]):
        out[:, column] = np.interp(frames, positions, values[:, column])
    return out
