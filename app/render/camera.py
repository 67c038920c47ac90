"""Cameras for the agent: a head-and-shoulders framing seen from the front or the side."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

View = Literal["front", "side", "three-quarter"]

VIEWS: tuple[View, ...] = ("front", "side", "three-quarter")


@dataclass(frozen=True, slots=True)
class Camera:
    """A perspective camera.

    Parameters
    ----------
    eye, target : tuple of float
        Camera position and the point it looks at (m).
    fov_y : float
        Vertical field of view (rad).
    """

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov_y: float = math.radians(22.0)
    near: float = 0.1
    far: float = 10.0

    def view(self) -> np.ndarray:
        """World → camera matrix [shape=(4, 4)] (y up, looking down -z)."""
        eye, target = np.asarray(self.eye), np.asarray(self.target)
        forward = target - eye
        forward /= np.linalg.norm(forward)
        right = np.cross(forward, (0.0, 1.0, 0.0))
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        matrix = np.eye(4)
        matrix[0, :3], matrix[1, :3], matrix[2, :3] = right, up, -forward
        matrix[:3, 3] = -matrix[:3, :3] @ eye
        return matrix

    def projection(self, aspect: float) -> np.ndarray:
        """Camera → clip matrix [shape=(4, 4)] for a width/height ``aspect``."""
        f = 1.0 / math.tan(self.fov_y / 2)
        near, far = self.near, self.far
        return np.array(
            [
                [f / aspect, 0.0, 0.0, 0.0],
                [0.0, f, 0.0, 0.0],
                [0.0, 0.0, (far + near) / (near - far), 2 * far * near / (near - far)],
                [0.0, 0.0, -1.0, 0.0],
            ]
        )

    def view_projection(self, aspect: float) -> np.ndarray:
        return self.projection(aspect) @ self.view()


def preset(view: View = "front", *, distance: float = 1.2) -> Camera:
    """The head-and-shoulders framing from ``view``: ``front``, ``side`` (the agent's left) or
    ``three-quarter``.

    The face sits a little above the middle of the picture with the shoulders below it, the
    framing of a video call.
    """
    target = (0.0, 1.61, 0.02)
    angle = {"front": 0.0, "side": math.pi / 2, "three-quarter": math.pi / 5}[view]
    eye = (
        target[0] + distance * math.sin(angle),
        target[1] + 0.03,
        target[2] + distance * math.cos(angle),
    )
    return Camera(eye=eye, target=target)
