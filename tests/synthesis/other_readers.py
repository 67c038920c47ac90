"""How other tools read laughlab's exports, written from their documented behaviour (no code of
theirs is copied), so that tests can check a file the way that tool would take it.

- :func:`greta_frames`: Greta's ``AnimationParametersFrameParser.readFromFile`` with
  ``AnimationParametersFrame.readFromString`` (isir/greta): the header line is skipped; the rest
  is read two physical lines at a time, a mask line and a value line; the value line's first
  token is the frame number; mask token *k* (counting from 1) is parameter *k*, and each set
  token takes the next value token, parsed as an ``int``.
- :func:`blender_bvh`: Blender's BVH importer (``io_anim_bvh/import_bvh.py``, ``read_bvh`` and
  ``_update_scene_fps``): lines split on whitespace; ``OFFSET`` two lines after each
  ``ROOT``/``JOINT``/``End Site`` and ``CHANNELS`` right after it; the channels of all joints
  numbered in file order; ``Frames: N`` and ``Frame Time: dt`` as two and three tokens; every
  later line a frame. A joint's rotation channels in file order (``Zrotation Xrotation
  Yrotation``) give the Euler order reversed (``YXZ``): the matrix is Rz · Rx · Ry. The scene
  rate becomes ``round(1 / dt)`` with ``fps_base = fps · dt`` stored as a 32-bit float.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


def greta_frames(path: Path) -> list[tuple[int, dict[int, int]]]:
    """(frame number, {parameter number: value}) for each frame, as Greta's reader takes them."""
    lines = path.read_text(encoding="ascii").split("\n")
    frames = []
    position = 1  # the header is skipped unread
    while position + 1 < len(lines) and lines[position].strip():
        masks, values = lines[position].split(), lines[position + 1].split()
        frame_number, numbers = int(values[0]), iter(values[1:])
        parameters = {
            k: int(next(numbers)) for k, token in enumerate(masks, start=1) if int(token) == 1
        }
        frames.append((frame_number, parameters))
        position += 2
    return frames


def axis_rotation(axis: str, angle: float) -> np.ndarray:
    """The right-handed rotation by ``angle`` (rad) about ``axis`` (``"X"``, ``"Y"``, ``"Z"``)."""
    c, s = np.cos(angle), np.sin(angle)
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


@dataclass
class BvhNode:
    name: str
    parent: str | None
    offset: tuple[float, float, float]
    rotation_channels: list[tuple[str, int]]
    """(axis, index on a motion line) of each rotation channel, in file order."""


@dataclass
class BlenderImport:
    nodes: dict[str, BvhNode]
    frame_count: int | None
    frame_time: float | None
    motion: np.ndarray
    """[shape=(frames, channels)] in degrees, as on the motion lines."""

    @property
    def scene_fps(self) -> tuple[int, float]:
        """(``scene.render.fps``, ``scene.render.fps_base``) after the import."""
        assert self.frame_time
        rate = 1.0 / self.frame_time
        fps = round(rate)
        return fps, float(np.float32(fps / rate))

    def rotation(self, joint: str, frame: int) -> np.ndarray:
        """The joint's local rotation matrix at ``frame`` (0 = the file's first frame)."""
        matrix = np.eye(3)
        for axis, index in self.nodes[joint].rotation_channels:
            matrix = matrix @ axis_rotation(axis, np.radians(self.motion[frame, index]))
        return matrix


def blender_bvh(path: Path) -> BlenderImport:
    lines = [line.split() for line in path.read_text().splitlines()]
    lines = [line for line in lines if line]
    assert lines[0][0].lower() == "hierarchy", "Blender: This is not a BVH file"
    nodes: dict[str, BvhNode] = {}
    stack: list[str | None] = [None]
    channel = -1
    frame_count = frame_time = None
    i = 0
    while i < len(lines) - 1:
        if lines[i][0].lower() in {"root", "joint"}:
            name = "_".join(lines[i][1:])
            i += 2
            offset = (float(lines[i][1]), float(lines[i][2]), float(lines[i][3]))
            i += 1
            rotations = []
            for token in lines[i][2:]:
                channel += 1
                if token.lower().endswith("rotation"):
                    rotations.append((token[0].upper(), channel))
            nodes[name] = BvhNode(name, stack[-1], offset, rotations)
            stack.append(name)
        if lines[i][0].lower() == "end" and lines[i][1:2] == ["Site"]:
            i += 2
            stack.append(None)
        if lines[i] == ["}"]:
            stack.pop()
        if len(lines[i]) == 1 and lines[i][0].lower() == "motion":
            i += 1
            if len(lines[i]) == 2 and lines[i][0].lower() == "frames:":
                frame_count = int(lines[i][1])
            i += 1
            if len(lines[i]) == 3 and lines[i][:2] == ["Frame", "Time:"]:
                frame_time = float(lines[i][2])
            i += 1
            break
        i += 1
    motion = np.array([[float(v) for v in line] for line in lines[i:]])
    return BlenderImport(nodes, frame_count, frame_time, motion)
