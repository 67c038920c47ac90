"""ARKit blendshapes as Live Link Face CSV (Unreal MetaHumans, Unity, Blender add-ons).

52 blendshapes in [0, 1] plus head and eye rotations, one row per frame with a timecode
``HH:MM:SS:FF.mmm``. Consumers match columns by name. The FAP → blendshape mapping is linear
and clipped; ``FULL_SCALE`` says which FAP value drives a blendshape to 1 (an amplitude a laugh
reaches: the jaw of a wide-open laugh, the lip corners of a broad smile). Left and right are the
face's own, in both MPEG-4 and ARKit. Head rotation is written in radians with ARKit's signs
(pitch up positive, so the FAP pitch is negated).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from synthesis.model import Animation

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


def blendshapes(animation: Animation) -> np.ndarray:
    """Blendshape and rotation values [shape=(T, 61)] in :data:`COLUMNS` order."""
    out = np.zeros((animation.n_frames, len(COLUMNS)))
    names = set(animation.names)
    for shape, (sources, full_scale) in MAPPING.items():
        present = [(n, s) for n, s in sources if n in names]
        if present:
            mean = sum(animation.column(n) * s for n, s in present) / len(present)
            out[:, COLUMNS.index(shape)] = np.clip(mean / full_scale, 0.0, 1.0)
    for column, channel, sign in (
        ("HeadYaw", "head_yaw", 1.0),
        ("HeadPitch", "head_pitch", -1.0),
        ("HeadRoll", "head_roll", 1.0),
    ):
        if channel in names:
            out[:, COLUMNS.index(column)] = sign * animation.column(channel)
    return out


def timecode(frame: int, fps: float) -> str:
    """Live Link Face's ``HH:MM:SS:FF.mmm`` for frame ``frame`` at ``fps``."""
    seconds = frame / fps
    whole = int(seconds)
    within = (seconds - whole) * fps
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours:02d}:{minutes:02d}:{secs:02d}:{int(within):02d}.{int((within % 1) * 1000):03d}"


def write_arkit_csv(animation: Animation, path: Path) -> None:
    values = blendshapes(animation)
    with path.open("w", encoding="ascii", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["Timecode", "BlendShapeCount", *COLUMNS])
        for i, row in enumerate(values):
            writer.writerow([timecode(i, animation.fps), len(COLUMNS), *(f"{v:.6f}" for v in row)])
