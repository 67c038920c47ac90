"""From animation channels to what the renderer needs per frame: FAP values and joint matrices.

:class:`PoseTrack` converts a whole :class:`~synthesis.model.Animation` once, so the render loop
only indexes prepared arrays. Channel conventions are those of :mod:`synthesis.faps`; unknown
channels are ignored and missing ones are neutral (0).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from app.agent import eyes, landmarks
from app.agent.model import AgentModel
from app.agent.skeleton import (
    JOINT_INDEX,
    JOINTS,
    REST_POSITIONS,
    joint_rotation,
    rotation_x,
    rotation_y,
    rotation_z,
    skinning_matrices,
)
from synthesis.faps import AXES, BODY_JOINTS, HEAD_CHANNELS
from synthesis.model import Animation

ANGLE_UNIT = 1e-5
"""Radians per MPEG-4 angle unit (eyeball FAPs)."""

CHEEK_SQUINT = 1.0 / 700.0
"""Lower-lid closure per unit of cheek lift: a raised cheek pushes the lower lid up (AU6)."""


@dataclass(frozen=True, slots=True)
class Pose:
    """One frame of the agent.

    Parameters
    ----------
    fap_values : np.ndarray [shape=(K,)]
        Values of the model's basis FAPs (FAPU).
    matrices : np.ndarray [shape=(J, 4, 4)]
        Skinning matrix of each joint.
    """

    fap_values: np.ndarray
    matrices: np.ndarray


def jaw_angle(open_jaw: float) -> float:
    """Jaw rotation (rad) that lowers the lower lip's midpoint by ``open_jaw`` MNS-FAPU."""
    pivot = REST_POSITIONS[JOINT_INDEX["jaw"]]
    lip_z = float(landmarks.skin_z(np.array(0.0), np.array(landmarks.MOUTH_Y)))
    dy, dz = landmarks.MOUTH_Y - pivot[1], lip_z - pivot[2]
    drop = max(open_jaw, 0.0) * landmarks.FAPU_METRES["MNS"]
    radius = np.hypot(dy, dz)
    # rotating (dy, dz) by a about x gives height dy·cos a − dz·sin a = R·cos(a + β)
    beta = np.arctan2(dz, dy)
    target = np.clip((dy - drop) / radius, -1.0, 1.0)
    return float(np.arccos(target) - beta)


def lid_angles(top: float, bottom: float) -> tuple[float, float]:
    """Rotations (rad, positive = down) of the upper and lower lid for closures in IRISD-FAPU.

    1024 closes a lid fully: the upper lid comes down, the lower lid up, to the line where they
    meet; the upper lid never passes below the lower one.
    """
    top_fraction, bottom_fraction = np.clip([top / 1024, bottom / 1024], -0.3, 1.0)
    upper_edge = eyes.UPPER_REST + top_fraction * (eyes.CLOSED - eyes.UPPER_REST)
    lower_edge = eyes.LOWER_REST + bottom_fraction * (eyes.CLOSED - eyes.LOWER_REST)
    if upper_edge < lower_edge:
        middle = 0.5 * (upper_edge + lower_edge)
        upper_edge, lower_edge = middle, middle - 1e-3
    return float(eyes.UPPER_REST - upper_edge), float(eyes.LOWER_REST - lower_edge)


def _rotations(values: Mapping[str, float]) -> np.ndarray:
    """Local rotation of every joint [shape=(J, 3, 3)] from one frame's channel values."""
    rotations = np.tile(np.eye(3), (len(JOINTS), 1, 1))
    for joint in BODY_JOINTS:
        angles = [values.get(f"{joint}.{axis}", 0.0) for axis in AXES]
        if any(angles):
            rotations[JOINT_INDEX[joint]] = joint_rotation(joint, *angles)
    pitch, yaw, roll = (values.get(name, 0.0) for name in HEAD_CHANNELS)
    head = rotation_y(yaw) @ rotation_x(pitch) @ rotation_z(-roll)
    skull = JOINT_INDEX["skullbase"]
    rotations[skull] = rotations[skull] @ head
    rotations[JOINT_INDEX["jaw"]] = rotation_x(jaw_angle(values.get("open_jaw", 0.0)))
    for side, name in (("l", "l"), ("r", "r")):
        lift = max(values.get(f"lift_{name}_cheek", 0.0), 0.0) * CHEEK_SQUINT * 1024
        upper, lower = lid_angles(
            values.get(f"close_t_{name}_eyelid", 0.0),
            values.get(f"close_b_{name}_eyelid", 0.0) + lift,
        )
        rotations[JOINT_INDEX[f"{side}_upper_lid"]] = rotation_x(upper)
        rotations[JOINT_INDEX[f"{side}_lower_lid"]] = rotation_x(lower)
        eye_yaw = values.get(f"yaw_{name}_eyeball", 0.0) * ANGLE_UNIT
        eye_pitch = values.get(f"pitch_{name}_eyeball", 0.0) * ANGLE_UNIT
        rotations[JOINT_INDEX[f"{side}_eye"]] = rotation_y(eye_yaw) @ rotation_x(eye_pitch)
    return rotations


def pose_from_values(model: AgentModel, values: Mapping[str, float]) -> Pose:
    """The pose for one frame given as ``{channel: value}`` (missing channels are 0)."""
    fap_values = np.array([values.get(name, 0.0) for name in model.fap_names], dtype=np.float32)
    return Pose(fap_values, skinning_matrices(_rotations(values)).astype(np.float32))


def neutral_pose(model: AgentModel) -> Pose:
    return pose_from_values(model, {})


class PoseTrack:
    """Every frame of an animation as prepared poses; :meth:`at` picks the frame for a time.

    Parameters
    ----------
    model : AgentModel
    animation : Animation
    """

    def __init__(self, model: AgentModel, animation: Animation) -> None:
        self.fps = animation.fps
        self.n_frames = animation.n_frames
        names = animation.names
        self.fap_values = np.zeros((animation.n_frames, len(model.fap_names)), dtype=np.float32)
        for k, name in enumerate(model.fap_names):
            if name in names:
                self.fap_values[:, k] = animation.column(name)
        self.matrices = np.empty((animation.n_frames, len(JOINTS), 4, 4), dtype=np.float32)
        for frame in range(animation.n_frames):
            row = dict(zip(names, animation.values[frame].tolist(), strict=True))
            self.matrices[frame] = skinning_matrices(_rotations(row))

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps

    def frame_at(self, seconds: float) -> int:
        """Frame shown at ``seconds`` (frame i covers [i/fps, (i+1)/fps)), clamped to the track."""
        return int(np.clip(np.floor(seconds * self.fps + 1e-9), 0, max(self.n_frames - 1, 0)))

    def pose(self, frame: int) -> Pose:
        return Pose(self.fap_values[frame], self.matrices[frame])

    def at(self, seconds: float) -> Pose:
        return self.pose(self.frame_at(seconds))


def posed_positions(model: AgentModel, pose: Pose) -> np.ndarray:
    """Vertex positions [shape=(N, 3)] after FAP deformation and skinning, on the CPU.

    The same arithmetic as the vertex shader; used by tests and tools that need geometry.
    """
    rest = model.deformed_positions(pose.fap_values.astype(float))
    mesh = model.mesh
    homogeneous = np.hstack([rest, np.ones((len(rest), 1))])
    blended = np.einsum("nk,nkab->nab", mesh.weights, pose.matrices.astype(float)[mesh.joints])
    return np.einsum("nab,nb->na", blended, homogeneous)[:, :3]
