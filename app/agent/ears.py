"""The ears: a curled shell on each side of the head, where a short cut leaves them free.

Each ear is a grid of rings around its centre, from the root inside the skin out to the
rim. The rim (the helix) stands out from the head most at the back and rolls over at its edge;
the bowl in front of it (the concha) sinks towards the ear's opening and lies in shadow.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from app.agent import landmarks
from app.agent.mesh import Material, Part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX
from app.agent.style import Style

EAR_CENTRE: Final[tuple[float, float]] = (1.641, landmarks.HEAD_Z0 - 0.019)
"""Height and depth of each ear's centre (m): from the brow's level to the nose's base, a
little behind the middle of the head, as in a face seen from the side."""

EAR_HALF_SIZE: Final[tuple[float, float]] = (0.0135, 0.0285)
"""Half the ear's width (front to back) and half its height (m)."""


def _skull_x(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Half-width of the skull at height ``y`` and depth ``z`` (the superellipse solved for x)."""
    depth = landmarks.back_depth(y)
    across = np.clip(np.abs(z - landmarks.HEAD_Z0) / np.maximum(depth, 1e-6), 0.0, 1.0)
    power = landmarks.SUPERELLIPSE
    return landmarks.half_width(y) * (1.0 - across**power) ** (1.0 / power)


def _relief(ring: np.ndarray, around: np.ndarray) -> np.ndarray:
    """How far the ear stands out of the skin (m) at ``ring`` (0 centre, 1 rim) and angle
    ``around`` (0 at the top, π/2 at the back)."""
    back = 0.55 + 0.45 * np.maximum(np.sin(around), 0.0)
    lobe = smoothstep(0.4, 1.0, -np.cos(around))
    helix = 0.0085 * smoothstep(0.5, 0.9, ring) * back * (1 - 0.55 * lobe)
    roll = -0.0028 * smoothstep(0.9, 1.0, ring) * (1 - lobe)
    concha = -0.0032 * np.exp(-(((ring - 0.3) / 0.22) ** 2)) * (0.6 + 0.4 * np.cos(around - 2.4))
    return -0.0012 + 0.0048 * ring + helix + roll + concha


def build_ear(side: str, style: Style) -> Part:
    """One ear (``"l"`` on +x, ``"r"`` on -x), skinned to the skull."""
    sign = 1.0 if side == "l" else -1.0
    ring = np.linspace(0.0, 1.0, 10)[:, None]
    around = np.linspace(0.0, 2 * np.pi, 25)[:-1][None, :]
    width, height = EAR_HALF_SIZE
    # wider at the top, a narrower lobe below; the top leans back
    narrow = 1.0 - 0.3 * smoothstep(0.2, 1.0, -np.cos(around))
    forward = -width * ring * np.sin(around) * narrow
    up = height * ring * np.cos(around)
    tilt = np.radians(14.0)
    y = EAR_CENTRE[0] + up * np.cos(tilt) + forward * np.sin(tilt)
    z = EAR_CENTRE[1] + forward * np.cos(tilt) - up * np.sin(tilt)
    x = sign * (_skull_x(y, z) + _relief(ring, around))
    grid = np.stack([x, y, z], -1)
    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(*grid.shape[:2], wrap=True)
    if sign < 0:
        triangles = triangles[:, ::-1]
    n = len(positions)
    bowl = np.exp(-(((ring - 0.3) / 0.25) ** 2)) * np.ones_like(around)
    groove = smoothstep(0.55, 0.8, ring) * (1 - smoothstep(0.85, 0.97, ring))
    occlusion = (1.0 - 0.45 * bowl - 0.2 * groove * np.ones_like(around)).reshape(-1)
    # thinner skin: the ears are a little redder than the face
    colors = np.broadcast_to(
        np.asarray(style.skin) * 0.7 + 0.3 * np.asarray(style.blush), (n, 3)
    ).copy()
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = JOINT_INDEX["skullbase"]
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    return Part(positions, triangles, colors, Material.SKIN, joints, weights, occlusion=occlusion)
