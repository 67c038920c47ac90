"""BVH motion capture files (Blender, MotionBuilder): the paper's upper-body joints.

Hierarchy: Hips → Spine (vl2) → Spine1 (vt10) → Spine2 (vt6) → Spine3 (vt3) → Neck (vc4) →
Head (skullbase, then the head rotation FAPs 48–50), and under Spine3 LeftCollar/RightCollar
(sternoclavicular) → LeftShoulder/RightShoulder (acromioclavicular) → LeftArm/RightArm
(shoulder). Offsets in centimetres; the character stands along +Y and faces +Z, so its left
is +X. Rotations in degrees, ``Zrotation Xrotation Yrotation``: the local rotation is
Rz · Rx · Ry, the order Blender's importer (``io_anim_bvh``) and bvhio compose the channels in.

A joint's rotation is the agent's own, Ry(Y) · Rx(X) · Rz(Z) with

- spine, neck, head, arms: X = pitch (bending forward), Y = yaw (turning left), Z = −roll;
- collars and shoulders, which raise with roll and come forward with yaw, mirrored between the
  left (Z = +roll, Y = −yaw) and right side (Z = −roll, Y = +yaw);

re-expressed as the Z, X, Y angles that give the same rotation in the file's order (for the
head, the skull base's rotation and then the head's). ``Frame Time`` is written with ten
significant digits, so that Blender sets a scene rate of exactly 25, 30 or 60 frames/s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from synthesis.model import Animation


@dataclass(frozen=True, slots=True)
class BvhJoint:
    name: str
    sources: tuple[str, ...]
    """laughlab joints whose rotations add up into this BVH joint."""
    offset: tuple[float, float, float]
    parent: str | None
    side: str = ""
    end_site: tuple[float, float, float] | None = None


ARM = (0.0, -28.0, 0.0)
"""End of the upper arm, hanging down."""

JOINTS: tuple[BvhJoint, ...] = (
    BvhJoint("Hips", (), (0.0, 0.0, 0.0), None),
    BvhJoint("Spine", ("vl2",), (0.0, 10.0, 0.0), "Hips"),
    BvhJoint("Spine1", ("vt10",), (0.0, 12.0, 0.0), "Spine"),
    BvhJoint("Spine2", ("vt6",), (0.0, 10.0, 0.0), "Spine1"),
    BvhJoint("Spine3", ("vt3",), (0.0, 10.0, 0.0), "Spine2"),
    BvhJoint("Neck", ("vc4",), (0.0, 8.0, 0.0), "Spine3"),
    BvhJoint("Head", ("skullbase", "head"), (0.0, 8.0, 1.0), "Neck", end_site=(0.0, 18.0, 0.0)),
    BvhJoint("LeftCollar", ("l_sternoclavicular",), (3.0, 6.0, 0.0), "Spine3", "left"),
    BvhJoint("LeftShoulder", ("l_acromioclavicular",), (13.0, 0.0, -1.0), "LeftCollar", "left"),
    BvhJoint("LeftArm", ("l_shoulder",), (4.0, -1.0, 0.0), "LeftShoulder", end_site=ARM),
    BvhJoint("RightCollar", ("r_sternoclavicular",), (-3.0, 6.0, 0.0), "Spine3", "right"),
    BvhJoint("RightShoulder", ("r_acromioclavicular",), (-13.0, 0.0, -1.0), "RightCollar", "right"),
    BvhJoint("RightArm", ("r_shoulder",), (-4.0, -1.0, 0.0), "RightShoulder", end_site=ARM),
)  # fmt: skip


def _angles(animation: Animation, source: str) -> np.ndarray:
    """Pitch, yaw, roll (rad) of one laughlab joint [shape=(T, 3)], zero where absent."""
    names = animation.names
    prefix = "head_" if source == "head" else f"{source}."
    out = np.zeros((animation.n_frames, 3))
    for k, axis in enumerate(("pitch", "yaw", "roll")):
        if prefix + axis in names:
            out[:, k] = animation.column(prefix + axis)
    return out


def _source_rotation(animation: Animation, source: str, side: str) -> Rotation:
    """The agent's rotation of one laughlab joint at every frame, in BVH axes."""
    pitch, yaw, roll = _angles(animation, source).T
    if side == "left":
        z, x, y = roll, pitch, -yaw
    else:  # the right collar's axes are the spine's; the left one mirrors them
        z, x, y = -roll, pitch, yaw
    return Rotation.from_euler("YXZ", np.column_stack([y, x, z]))  # Ry · Rx · Rz


def joint_rotations(animation: Animation, joint: BvhJoint) -> np.ndarray:
    """The BVH channels (Z, X, Y rotation in degrees) of ``joint`` [shape=(T, 3)]."""
    if animation.n_frames == 0:
        return np.zeros((0, 3))
    rotation = Rotation.identity(animation.n_frames)
    for source in joint.sources:
        rotation = rotation * _source_rotation(animation, source, joint.side)
    return rotation.as_euler("ZXY", degrees=True)  # Rz · Rx · Ry, the channels' order


def _hierarchy_lines(joint: BvhJoint, depth: int) -> list[str]:
    pad = "  " * depth
    keyword = "ROOT" if joint.parent is None else "JOINT"
    channels = (
        "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
        if joint.parent is None
        else "CHANNELS 3 Zrotation Xrotation Yrotation"
    )
    lines = [f"{pad}{keyword} {joint.name}", f"{pad}{{", f"{pad}  OFFSET {_xyz(joint.offset)}"]
    lines.append(f"{pad}  {channels}")
    for child in (j for j in JOINTS if j.parent == joint.name):
        lines.extend(_hierarchy_lines(child, depth + 1))
    if joint.end_site is not None:
        lines += [f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {_xyz(joint.end_site)}"]
        lines.append(f"{pad}  }}")
    lines.append(f"{pad}}}")
    return lines


def _xyz(values: tuple[float, float, float]) -> str:
    return " ".join(f"{v:.4f}" for v in values)


def depth_first(joint: BvhJoint = JOINTS[0]) -> list[BvhJoint]:
    """Joints in the order their channels appear on each motion line."""
    order = [joint]
    for child in (j for j in JOINTS if j.parent == joint.name):
        order.extend(depth_first(child))
    return order


def write_bvh(animation: Animation, path: Path) -> None:
    """Write the upper-body motion of ``animation`` as BVH (degrees, frame time 1/fps)."""
    columns = [np.zeros((animation.n_frames, 3))]  # root position
    columns += [joint_rotations(animation, j) for j in depth_first()]
    motion = np.hstack(columns)
    lines = ["HIERARCHY", *_hierarchy_lines(JOINTS[0], 0), "MOTION"]
    lines += [f"Frames: {animation.n_frames}", f"Frame Time: {1.0 / animation.fps:.10g}"]
    lines += [" ".join(f"{v:.5f}" for v in row) for row in motion]
    path.write_text("\n".join(lines) + "\n", encoding="ascii")
