"""The agent's skeleton: H-Anim joints of the upper body plus the jaw, eyes and eyelids.

Rest poses carry no rotation (every joint frame is parallel to the world frame), so a joint's
skinning matrix is ``world(joint) · translate(-rest_position)``. Rotations follow the channel
conventions of :mod:`synthesis.faps`: pitch positive bends forward (a nod), yaw turns to the
agent's left (+x), roll tilts to the agent's left; for the clavicles roll raises the shoulder
and yaw brings it forward.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np


@dataclass(frozen=True, slots=True)
class Joint:
    """A joint: its name, its parent's index (-1 for the root) and its rest position (m)."""

    name: str
    parent: int
    position: tuple[float, float, float]


def _joints() -> tuple[Joint, ...]:
    spec = (
        ("humanoid_root", "", (0.0, 0.95, 0.0)),
        ("vl2", "humanoid_root", (0.0, 1.05, -0.03)),
        ("vt10", "vl2", (0.0, 1.20, -0.04)),
        ("vt6", "vt10", (0.0, 1.30, -0.04)),
        ("vt3", "vt6", (0.0, 1.39, -0.035)),
        ("vc4", "vt3", (0.0, 1.47, -0.02)),
        ("skullbase", "vc4", (0.0, 1.56, -0.005)),
        ("l_sternoclavicular", "vt3", (0.025, 1.45, 0.035)),
        ("r_sternoclavicular", "vt3", (-0.025, 1.45, 0.035)),
        ("l_acromioclavicular", "l_sternoclavicular", (0.15, 1.47, -0.005)),
        ("r_acromioclavicular", "r_sternoclavicular", (-0.15, 1.47, -0.005)),
        ("l_shoulder", "l_acromioclavicular", (0.185, 1.445, -0.01)),
        ("r_shoulder", "r_acromioclavicular", (-0.185, 1.445, -0.01)),
        ("jaw", "skullbase", (0.0, 1.632, 0.0)),
        ("l_eye", "skullbase", (0.032, 1.662, 0.057)),
        ("r_eye", "skullbase", (-0.032, 1.662, 0.057)),
        ("l_upper_lid", "skullbase", (0.032, 1.662, 0.057)),
        ("r_upper_lid", "skullbase", (-0.032, 1.662, 0.057)),
        ("l_lower_lid", "skullbase", (0.032, 1.662, 0.057)),
        ("r_lower_lid", "skullbase", (-0.032, 1.662, 0.057)),
    )
    names = [name for name, _, _ in spec]
    return tuple(
        Joint(name, names.index(parent) if parent else -1, position)
        for name, parent, position in spec
    )


JOINTS: Final[tuple[Joint, ...]] = _joints()
"""Every joint, parents before children."""

JOINT_INDEX: Final[dict[str, int]] = {joint.name: i for i, joint in enumerate(JOINTS)}

MAX_JOINTS: Final[int] = 24
"""Size of the shader's joint-matrix array (at least ``len(JOINTS)``)."""

REST_POSITIONS: Final[np.ndarray] = np.array([j.position for j in JOINTS])
"""[shape=(J, 3)] rest position of each joint (m)."""

EYE_RADIUS: Final[float] = 0.0134
"""Eyeball radius (m)."""


def rotation_x(angle: float) -> np.ndarray:
    """3 × 3 rotation about +x; positive pitches the front (+z) downwards."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(angle: float) -> np.ndarray:
    """3 × 3 rotation about +y; positive turns the front (+z) towards +x."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(angle: float) -> np.ndarray:
    """3 × 3 rotation about +z; positive turns +x towards +y."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def joint_rotation(name: str, pitch: float, yaw: float, roll: float) -> np.ndarray:
    """Local rotation [shape=(3, 3)] of joint ``name`` from its channel angles (rad)."""
    if name.endswith("clavicular"):
        side = 1.0 if name.startswith("l_") else -1.0
        # the shoulder tip lies at ±x: raising it is a rotation about z whose sign follows the side
        return rotation_y(-side * yaw) @ rotation_x(pitch) @ rotation_z(side * roll)
    return rotation_y(yaw) @ rotation_x(pitch) @ rotation_z(-roll)


def skinning_matrices(rotations: np.ndarray) -> np.ndarray:
    """Skinning matrices of every joint from local rotations.

    Parameters
    ----------
    rotations : np.ndarray [shape=(J, 3, 3)]
        Local rotation of each joint of :data:`JOINTS` about its rest position.

    Returns
    -------
    np.ndarray [shape=(J, 4, 4)]
        ``world(joint) · translate(-rest)``: maps rest positions to posed positions.
    """
    count = len(JOINTS)
    world_rotation = np.empty((count, 3, 3))
    world_origin = np.empty((count, 3))
    for i, joint in enumerate(JOINTS):
        if joint.parent < 0:
            world_rotation[i] = rotations[i]
            world_origin[i] = REST_POSITIONS[i]
            continue
        parent_rotation = world_rotation[joint.parent]
        offset = REST_POSITIONS[i] - REST_POSITIONS[joint.parent]
        world_rotation[i] = parent_rotation @ rotations[i]
        world_origin[i] = world_origin[joint.parent] + parent_rotation @ offset
    matrices = np.zeros((count, 4, 4))
    matrices[:, :3, :3] = world_rotation
    matrices[:, :3, 3] = world_origin - np.einsum("jab,jb->ja", world_rotation, REST_POSITIONS)
    matrices[:, 3, 3] = 1.0
    return matrices


def blend_weights(
    height: np.ndarray, levels: list[tuple[float, str]]
) -> tuple[np.ndarray, np.ndarray]:
    """Skinning along a vertical chain: piecewise-linear blend between joints by height.

    Parameters
    ----------
    height : np.ndarray [shape=(N,)]
        Vertex heights (m).
    levels : list of (height, joint name), increasing heights
        Below the first level the first joint has full weight, above the last the last.

    Returns
    -------
    joints, weights : np.ndarray [shape=(N, 4)]
    """
    heights = np.array([h for h, _ in levels])
    indices = np.array([JOINT_INDEX[name] for _, name in levels])
    position = np.interp(height, heights, np.arange(len(levels)))
    lower = np.floor(position).astype(int)
    upper = np.minimum(lower + 1, len(levels) - 1)
    fraction = position - lower
    joints = np.zeros((len(height), 4), dtype=np.int32)
    weights = np.zeros((len(height), 4))
    joints[:, 0], joints[:, 1] = indices[lower], indices[upper]
    weights[:, 0], weights[:, 1] = 1.0 - fraction, fraction
    return joints, weights
