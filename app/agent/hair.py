"""Hair: a soft chin-length bob with a side-swept fringe, cut in two layers around the skull.

Each row of the shell is a ring around the skull at one height; below the widest part of the
head the hair falls straight down rather than following the skull in. The ring leaves a gap for
the face that widens from the fringe down to the cheeks.
"""

from __future__ import annotations

import numpy as np

from app.agent import landmarks
from app.agent.mesh import Material, Part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX
from app.agent.style import Style

BOTTOM_Y = 1.586
"""Height of the bob's lower edge beside the face (m), about the jaw line; it rises towards the
nape."""

NAPE_RISE = 0.008
"""How much higher the bob ends at the back than beside the face (m)."""

FALL_Y = 1.665
"""Below this height the hair no longer follows the skull in but falls, curling under at the
ends."""


def _face_gap(y: np.ndarray) -> np.ndarray:
    """Half-angle (rad) of the face opening at height ``y``: none above the fringe.

    Beside the cheeks the hair is tucked back to the side of the head, so the whole face
    shows and the hair frames it.
    """
    hairline = 1.716
    temples = smoothstep(hairline + 0.012, hairline - 0.02, y)
    return (
        0.34
        + 0.74 * temples
        + 0.3 * smoothstep(1.70, 1.645, y)
        # swept back towards the jaw, so the side's front edge slants rather than hangs
        + 0.22 * smoothstep(1.65, 1.59, y)
        - 0.34 * smoothstep(hairline - 0.004, hairline + 0.016, y)
    )


def _ring(y: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Hair points at nominal height ``y`` [shape=(R, 1)] and ``u`` ∈ [0, 1] [shape=(1, C)]."""
    gap = np.maximum(_face_gap(y), 0.0)
    # closed above the fringe's parting: no hairline slit where the opening narrows to nothing
    gap = gap * smoothstep(0.02, 0.12, gap)
    theta = gap + u * (2 * np.pi - 2 * gap)
    # the lower edge rises from the jaw beside the face to the nape
    back = smoothstep(1.5, 2.9, np.abs(np.angle(np.exp(1j * theta))))
    falling = smoothstep(FALL_Y, BOTTOM_Y, y)
    y = y + NAPE_RISE * back * falling
    skull_y = np.maximum(y, FALL_Y)
    volume = 0.0085 + 0.011 * smoothstep(1.76, 1.66, y) + 0.004 * smoothstep(1.79, 1.765, y)
    point = landmarks.skull_point(theta, skull_y, inflate=0.0)
    centre = np.stack(
        [np.zeros_like(point[..., 0]), skull_y, np.full_like(theta, landmarks.HEAD_Z0)], -1
    )
    radial = point - centre
    radial[..., 1] = radial[..., 1] * 0.35 + 1e-6
    radial /= np.linalg.norm(radial, axis=-1, keepdims=True)
    point = point + volume[..., None] * radial
    point[..., 1] = y
    # below the widest part the bob rounds in, and its ends curl under towards the neck
    bottom = BOTTOM_Y + NAPE_RISE * back
    tuck = (
        0.08 * smoothstep(FALL_Y, bottom, y) ** 1.6
        + 0.16 * smoothstep(bottom + 0.04, bottom, y) ** 2.5
    )
    offset = point - np.stack([np.zeros_like(theta), y, np.full_like(theta, landmarks.HEAD_Z0)], -1)
    offset[..., 1] = 0.0
    point = point - tuck[..., None] * offset
    edge = np.minimum(u, 1 - u) * (2 * np.pi - 2 * gap)
    # thin out towards the face edge so the hair meets the skin like a hairline
    thin = smoothstep(0.0, 0.25, edge)
    point[..., 2] -= (1 - thin) * 0.004 * np.cos(theta)
    return point


def build_hair(style: Style) -> list[tuple[str, Part]]:
    """The bob as named parts, skinned to the skull: its underlayer and its top layer."""
    # the top layer first: drawn before the underlayer, it hides it from the depth test
    return [("hair_layer", _bob_layer(style)), ("hair", _bob_shell(style))]


UNDERLAYER_TOP = 1.65
"""Height (m) of the underlayer's upper edge: above it the top layer covers the skull alone."""


def _bob_shell(style: Style) -> Part:
    """The bob's underlayer, from under the top layer to its ends at the jaw."""
    rows = np.linspace(UNDERLAYER_TOP, BOTTOM_Y, 11)
    u = np.linspace(0.0, 1.0, 49)
    grid = _ring(rows[:, None], u[None, :])
    shade = 1 - 0.22 * smoothstep(1.65, BOTTOM_Y, rows)[:, None] * np.ones_like(u)
    occlusion = 0.6 + 0.4 * smoothstep(BOTTOM_Y, 1.64, rows)[:, None] * np.ones_like(u)
    # the top layer's locks shade the hair just below their tips, so the layers read apart
    below = rows[:, None] - _lock_ends(u)[None, :]
    shadow = np.exp(-(((below + 0.005) / 0.006) ** 2)) * (below < 0.004)
    shade, occlusion = shade * (1 - 0.4 * shadow), occlusion * (1 - 0.3 * shadow)
    return hair_part(style, grid, shade * _strands(u, seed=7), occlusion, crown=False)


LAYER_LIFT = 0.0034
"""How far the bob's top layer lies outside its underlayer (m)."""


def _lock_ends(u: np.ndarray) -> np.ndarray:
    """Height (m) where the top layer ends at ``u`` around the head: in locks, each ending in
    a rounded point, their lengths varying around the head."""
    lock = np.abs(np.sin(u * np.pi * 13.0)) ** 0.6
    return 1.618 + 0.016 * (1 - lock) + 0.006 * np.sin(u * 37.0)


def _bob_layer(style: Style) -> Part:
    """The top layer: from the crown over the underlayer, ending in locks above its ends, so
    the bob reads as cut in layers rather than as one helmet."""
    u = np.linspace(0.0, 1.0, 53)
    ends = _lock_ends(u)
    top = np.linspace(0.5 * np.pi, 0.0, 8)[:-1]
    crown = 1.74 + (landmarks.HEAD_TOP_Y + 0.004 - 1.74) * np.sin(top)
    t = np.linspace(0.0, 1.0, 13)[:, None]
    rows = np.concatenate([crown[:, None] * np.ones_like(u), 1.74 + t * (ends - 1.74)])
    grid = _ring(rows, u[None, :])
    centre = np.stack(
        [np.zeros_like(rows), grid[..., 1], np.full_like(rows, landmarks.HEAD_Z0)], -1
    )
    outward = grid - centre
    outward /= np.maximum(np.linalg.norm(outward, axis=-1, keepdims=True), 1e-9)
    # the lock's tip lies on the underlayer, so no edge floats in the air
    along = np.concatenate([np.zeros((len(crown), 1)), t]) * np.ones_like(u)
    grid = grid + (LAYER_LIFT * (1 - smoothstep(0.85, 1.0, along)))[..., None] * outward
    shade = 1.06 - 0.1 * along
    occlusion = 1.0 - 0.25 * smoothstep(0.8, 1.0, along)
    return hair_part(style, grid, shade * _strands(u, seed=11), occlusion)


def _strands(u: np.ndarray, *, seed: int) -> np.ndarray:
    """Brightness of the strands around the head [shape=(1, C)]."""
    rng = np.random.default_rng(seed)
    return (1.0 + 0.1 * np.sin(u * 151.0) + 0.05 * rng.standard_normal(len(u)))[None, :]


def hair_part(
    style: Style,
    grid: np.ndarray,
    shade: np.ndarray,
    occlusion: np.ndarray,
    *,
    crown: bool = True,
) -> Part:
    """A hair shell from its grid [shape=(R, C, 3)] (rows down the head, columns around it),
    brightness and occlusion [shape=(R, C)]. With ``crown`` the first row closes in one point
    with its normal straight up; where the first and last columns meet they share normals."""
    grid = grid.copy()
    if crown:
        grid[0] = grid[1].mean(axis=0)
    n_rows, n_cols = grid.shape[:2]
    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(n_rows, n_cols)
    colors = np.asarray(style.hair) * shade.reshape(-1, 1)
    n = len(positions)
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = JOINT_INDEX["skullbase"]
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    part = Part(
        positions,
        triangles,
        colors,
        Material.HAIR,
        joints,
        weights,
        occlusion=occlusion.reshape(-1),
    )
    normals = part.normals.reshape(n_rows, n_cols, 3)
    meeting = np.linalg.norm(grid[:, 0] - grid[:, -1], axis=-1) < 1e-6
    shared = normals[meeting, 0] + normals[meeting, -1]
    shared /= np.maximum(np.linalg.norm(shared, axis=-1, keepdims=True), 1e-9)
    normals[meeting, 0] = normals[meeting, -1] = shared
    if crown:
        normals[0] = (0.0, 1.0, 0.0)
    part.normals = normals.reshape(-1, 3)
    return part
