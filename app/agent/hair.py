"""Hair: a soft chin-length bob with a side-swept fringe, a shell around the skull.

Each row of the shell is a ring around the skull at one height; below the widest part of the
head the hair falls straight down rather than following the skull in. The ring leaves a gap for
the face that widens from the fringe down to the cheeks.
"""

from __future__ import annotations

import numpy as np

from app.agent import landmarks as lm
from app.agent.mesh import Material, Part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX
from app.agent.style import Style

BOTTOM_Y = 1.585
"""Height of the bob's lower edge (m), about the jaw line."""


def _face_gap(y: np.ndarray) -> np.ndarray:
    """Half-angle (rad) of the face opening at height ``y``: none above the fringe."""
    hairline = 1.716
    temples = smoothstep(hairline + 0.012, hairline - 0.02, y)
    return (
        0.34
        + 0.62 * temples
        + 0.2 * smoothstep(1.70, 1.64, y)
        - 0.34 * smoothstep(hairline - 0.004, hairline + 0.016, y)
    )


def _ring(y: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Hair points at height ``y`` [shape=(R, 1)] and parameter ``u`` ∈ [0, 1] [shape=(1, C)]."""
    gap = np.maximum(_face_gap(y), 0.0)
    # asymmetric: the fringe sweeps from a parting on the agent's right across to its left
    theta = gap + u * (2 * np.pi - 2 * gap)
    skull_y = np.maximum(y, 1.655) + 0 * theta
    y = y + 0 * theta
    volume = 0.0095 + 0.011 * smoothstep(1.75, 1.64, y) + 0.004 * smoothstep(1.79, 1.76, y)
    fall = smoothstep(1.655, BOTTOM_Y, y)
    volume = volume + 0.004 * fall
    point = lm.skull_point(theta, skull_y, inflate=0.0)
    centre = np.stack(
        [np.zeros_like(point[..., 0]), skull_y + 0 * theta, np.full_like(theta, lm.HEAD_Z0)], -1
    )
    radial = point - centre
    radial[..., 1] = radial[..., 1] * 0.35 + 1e-6
    radial /= np.linalg.norm(radial, axis=-1, keepdims=True)
    point = point + volume[..., None] * radial
    point[..., 1] = y + 0 * theta
    # the bob's ends curl slightly in towards the neck
    point[..., 0] *= 1.0 - 0.05 * smoothstep(BOTTOM_Y + 0.02, BOTTOM_Y, y)
    edge = np.minimum(u, 1 - u) * (2 * np.pi - 2 * gap)
    # thin out towards the face edge so the hair meets the skin like a hairline
    thin = smoothstep(0.0, 0.25, edge)
    point[..., 2] -= (1 - thin) * 0.004 * np.cos(theta)
    return point


def build_hair(style: Style) -> Part:
    """The hair shell, skinned to the skull."""
    top = np.linspace(0.5 * np.pi, 0.0, 10)[:-1]
    crown_rows = lm.HEAD_TOP_Y - 0.002 - (lm.HEAD_TOP_Y - 1.74) * (1 - np.sin(top))
    crown_rows = 1.74 + (lm.HEAD_TOP_Y + 0.004 - 1.74) * np.sin(top)
    rows = np.concatenate([crown_rows, np.linspace(1.74, BOTTOM_Y, 34)])
    u = np.linspace(0.0, 1.0, 73)
    grid = _ring(rows[:, None], u[None, :])
    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(len(rows), len(u))
    rng = np.random.default_rng(7)
    strands = 1.0 + 0.12 * np.sin(u * 173.0)[None, :] * np.ones((len(rows), 1))
    strands += 0.06 * rng.standard_normal((1, len(u)))
    shade = strands * (1 - 0.25 * smoothstep(1.65, BOTTOM_Y, rows))[:, None]
    colors = np.asarray(style.hair) * shade.reshape(-1, 1)
    n = len(positions)
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = JOINT_INDEX["skullbase"]
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    occlusion = (0.6 + 0.4 * smoothstep(BOTTOM_Y, 1.64, rows)[:, None] * np.ones_like(u)).reshape(
        -1
    )
    return Part(positions, triangles, colors, Material.HAIR, joints, weights, occlusion=occlusion)
