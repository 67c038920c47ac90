"""The head's skin: a dense grid over the skull and face with the mouth cut open between the lips.

Rows run down the head, columns around it, denser where the face has detail. Along the mouth line
the grid is split: the upper lip's edge and the lower lip's edge are separate vertices (touching
at rest), each continued by a short inner-lip surface that curls into the mouth, so an opening
jaw shows lip thickness rather than a paper edge.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from app.agent import landmarks
from app.agent.hair_short import under_short_hair
from app.agent.mesh import Material, Part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX
from app.agent.style import Style


def _sample(spacing: np.ndarray, grid: np.ndarray, count_hint: float = 1.0) -> np.ndarray:
    """Points along ``grid`` placed ``spacing(grid)`` apart (a cumulative-density sampler)."""
    density = 1.0 / (spacing * count_hint)
    cumulative = np.concatenate(
        [[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(grid))]
    )
    count = round(cumulative[-1])
    return np.interp(np.linspace(0.0, cumulative[-1], count + 1), cumulative, grid)


def head_rows() -> np.ndarray:
    """Heights of the grid rows, top to bottom, one exactly on the mouth line."""
    y = np.linspace(landmarks.HEAD_BOTTOM_Y, landmarks.HEAD_TOP_Y, 2000)
    slope = np.gradient(landmarks.front_depth(y), y)
    arc = np.sqrt(1.0 + slope**2)
    # the hair covers the skull above the forehead: fine rows only where the face is
    spacing = np.full_like(y, 0.0062)
    spacing = np.where((y > 1.555) & (y < 1.71), 0.0036, spacing)
    spacing = np.where((y > 1.578) & (y < 1.612), 0.0023, spacing)
    spacing = np.convolve(spacing, np.ones(60) / 60, mode="same")
    spacing[:30], spacing[-30:] = spacing[30], spacing[-31]
    rows = _sample(spacing / arc, y)[::-1]
    rows[np.argmin(np.abs(rows - landmarks.MOUTH_Y))] = landmarks.MOUTH_Y
    return rows


def head_columns() -> np.ndarray:
    """Longitudes of the grid columns in [-π, π), 0 at the front, denser across the face."""
    theta = np.linspace(-np.pi, np.pi, 4000)
    # the back of the head lies under the hair
    spacing = 0.041 + 0.2 * smoothstep(0.55, 1.7, np.abs(theta))
    columns = _sample(spacing, theta)[:-1]
    return columns - columns[np.argmin(np.abs(columns))]


def build_head(style: Style) -> tuple[Part, dict[str, np.ndarray]]:
    """The head skin part and per-vertex tags for the FAP regions.

    Returns
    -------
    part : Part
    tags : dict
        ``"lower"`` [shape=(N,)] 1 for vertices that move with the lower lip and jaw, 0 for those
        of the upper lip, fractional in between; ``"outer"`` 0 on the lips' inner contour, 1
        from the vermilion border out; ``"inner_lip"`` 1 on the inner lip surfaces.
    """
    rows, columns = head_rows(), head_columns()
    theta, y = np.meshgrid(columns, rows)
    grid = widen_jaw(landmarks.skin_point(theta, y), style.jaw)
    n_rows, n_cols = theta.shape
    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(n_rows, n_cols, wrap=True)
    mouth_row = int(np.argmin(np.abs(rows - landmarks.MOUTH_Y)))
    seam = np.flatnonzero(np.abs(grid[mouth_row, :, 0]) < landmarks.MOUTH_HALF_WIDTH - 0.0004)
    seam = seam[np.abs(columns[seam]) < 1.0]
    positions, triangles, duplicate = _split_mouth(positions, triangles, mouth_row, n_cols, seam)
    upper_rim = mouth_row * n_cols + seam
    corner_cols = np.array([seam[0] - 1, seam[-1] + 1])
    upper = np.concatenate(
        [[mouth_row * n_cols + corner_cols[0]], upper_rim, [mouth_row * n_cols + corner_cols[1]]]
    )
    lower = np.concatenate([[upper[0]], duplicate, [upper[-1]]])
    positions, triangles, inner = _add_inner_lips(positions, triangles, upper, lower)
    triangles = triangles[~_under_hair(positions, triangles, style)]
    part = _skin_part(style, positions, triangles, inner)
    lower_tag = _lower_tag(positions, len(grid.reshape(-1, 3)), duplicate, inner)
    part.joints[:, 0] = JOINT_INDEX["skullbase"]
    part.joints[:, 1] = JOINT_INDEX["jaw"]
    part.weights[:, 0] = 1.0 - _jaw_weight(positions, lower_tag)
    part.weights[:, 1] = 1.0 - part.weights[:, 0]
    tags = {"lower": lower_tag, "outer": _outer_tag(positions, inner)}
    return part, tags | {"inner_lip": (inner != 0).astype(float)}


def widen_jaw(points: np.ndarray, amount: float) -> np.ndarray:
    """``points`` [shape=(..., 3)] with the jaw and chin ``amount`` (m) wider on each side.

    The mouth, the nose and everything from the cheekbones up stay where they are, so the FAP
    regions and the lips' borders hold for every jaw.
    """
    if amount == 0.0:
        return points
    x, y = points[..., 0], points[..., 1]
    sideways = smoothstep(0.026, 0.062, np.abs(x)) * smoothstep(1.628, 1.578, y)
    widened = points.copy()
    widened[..., 0] += np.sign(x) * amount * sideways
    # a squarer chin: the lower face a little fuller in front of the jaw's corners
    widened[..., 2] += (
        0.35
        * amount
        * smoothstep(0.03, 0.055, np.abs(x))
        * smoothstep(1.6, 1.56, y)
        * smoothstep(-0.02, 0.03, points[..., 2])
    )
    return widened


def _outer_tag(positions: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """0 on the lips' inner contour (the mouth line, the inner lips), 1 from the vermilion
    border outwards, smooth across the red of the lips."""
    x, y = positions[:, 0], positions[:, 1]
    above = y - landmarks.MOUTH_Y
    border = np.where(above >= 0, landmarks.upper_lip_border(x), landmarks.lower_lip_border(x))
    tag = smoothstep(0.1, 0.9, np.abs(above) / np.maximum(border, 0.0015))
    tag[inner != 0] = 0.0
    return tag


def _under_hair(positions: np.ndarray, triangles: np.ndarray, style: Style) -> np.ndarray:
    """Triangles [shape=(M,)] that the hair always hides (it moves with the skull): the crown,
    and for the bob the back of the head above the nape, for the short cut all skin a
    centimetre above its hairline."""
    if style.hair_cut == "short":
        return under_short_hair(positions)[triangles].all(axis=1)
    x, y, z = positions[triangles].mean(axis=1).T
    theta = np.arctan2(x, z - landmarks.HEAD_Z0)
    return (y > 1.748) | ((np.abs(theta) > 1.9) & (y > 1.62))


def _split_mouth(
    positions: np.ndarray, triangles: np.ndarray, row: int, n_cols: int, seam: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Give the lower lip its own copies of the seam vertices; returns their indices."""
    originals = row * n_cols + seam
    duplicate = len(positions) + np.arange(len(seam))
    remap = np.arange(len(positions))
    remap[originals] = duplicate
    below = np.zeros(len(triangles), dtype=bool)
    below |= np.any(triangles >= (row + 1) * n_cols, axis=1) & np.all(
        triangles >= row * n_cols, axis=1
    )
    below &= np.all(triangles < (row + 2) * n_cols, axis=1)
    triangles = triangles.copy()
    triangles[below] = remap[triangles[below]]
    return np.concatenate([positions, positions[originals]]), triangles, duplicate


def _add_inner_lips(
    positions: np.ndarray, triangles: np.ndarray, upper: np.ndarray, lower: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Strips that curl from each lip's edge back into the mouth.

    Returns positions and triangles with the strips appended and a per-vertex marker: +1 on the
    upper inner lip, -1 on the lower, 0 elsewhere.
    """
    rings = ((0.0009, -0.0022), (0.0026, -0.0048), (0.0052, -0.0075), (0.0075, -0.0100))
    marker = np.zeros(len(positions))
    new_positions, new_triangles, new_markers = [positions], [triangles], [marker]
    start = len(positions)
    for sign, rim in ((1.0, upper), (-1.0, lower)):
        rim_points = positions[rim]
        across = np.clip(1 - (rim_points[:, 0] / landmarks.MOUTH_HALF_WIDTH) ** 2, 0.0, 1.0) ** 0.5
        previous = rim
        for rise, depth in rings:
            ring = rim_points + np.stack(
                [0 * across, sign * rise * across, depth * across], axis=-1
            )
            indices = start + np.arange(len(rim))
            start += len(rim)
            new_positions.append(ring)
            new_markers.append(np.full(len(rim), sign))
            new_triangles.append(_strip(previous, indices, flip=sign < 0))
            previous = indices
    return (
        np.concatenate(new_positions),
        np.concatenate(new_triangles),
        np.concatenate(new_markers),
    )


def _strip(first: np.ndarray, second: np.ndarray, *, flip: bool) -> np.ndarray:
    a, b = first[:-1], first[1:]
    c, d = second[:-1], second[1:]
    triangles = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)])
    return triangles[:, ::-1] if flip else triangles


def _lower_tag(
    positions: np.ndarray, n_grid: int, duplicate: np.ndarray, inner: np.ndarray
) -> np.ndarray:
    """1 for the lower lip and jaw side of the mouth line, 0 above, smooth beyond the corners."""
    x, y = positions[:, 0], positions[:, 1]
    beyond = np.maximum(np.abs(x) - landmarks.MOUTH_HALF_WIDTH, 0.0)
    soft = 0.0006 + 0.35 * beyond
    tag = smoothstep(landmarks.MOUTH_Y + soft, landmarks.MOUTH_Y - soft, y)
    on_seam_row = np.isclose(y, landmarks.MOUTH_Y) & (np.abs(x) < landmarks.MOUTH_HALF_WIDTH)
    tag[:n_grid][on_seam_row[:n_grid]] = 0.0
    tag[duplicate] = 1.0
    tag[inner > 0], tag[inner < 0] = 0.0, 1.0
    return tag


def _jaw_weight(positions: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """How much each vertex follows the jaw: the lower face, fading towards the ears and neck."""
    x, y, z = positions.T
    boundary = landmarks.MOUTH_Y + 0.55 * np.maximum(np.abs(x) - landmarks.MOUTH_HALF_WIDTH, 0.0)
    below = smoothstep(boundary + 0.004, boundary - 0.010, y)
    near_mouth = np.abs(x) < landmarks.MOUTH_HALF_WIDTH - 0.0003
    below = np.where(near_mouth & (np.abs(y - landmarks.MOUTH_Y) < 0.004), lower, below)
    forward = smoothstep(-0.03, 0.03, z)
    return below * forward


STUBBLE_SHADE: Final[np.ndarray] = np.array([0.26, 0.24, 0.19])
"""How much a full stubble darkens the skin's red, green and blue: a cool, grey-blue shadow."""


def _stubble(positions: np.ndarray) -> np.ndarray:
    """Where a beard grows [shape=(N,)] in [0, 1]: the upper lip, chin, jaw and under the jaw,
    up the cheeks to the sideburns."""
    x, y, z = positions.T
    ax = np.abs(x)
    # from the nose's base down, and up the sides of the face to the sideburns
    top = (
        1.6115
        + 0.03 * smoothstep(0.03, 0.068, ax)
        - 0.012 * smoothstep(0.018, 0.04, ax) * (1 - smoothstep(0.05, 0.068, ax))
    )
    beard = smoothstep(top + 0.004, top - 0.006, y)
    # none on the lips' red (the shader draws it) nor on the apples of the cheeks
    beard *= 1.0 - 0.8 * np.exp(-(((ax - 0.036) / 0.012) ** 2) - ((y - 1.612) / 0.01) ** 2)
    beard *= smoothstep(-0.035, 0.0, z) * smoothstep(1.535, 1.55, y)
    return beard


def _skin_part(
    style: Style, positions: np.ndarray, triangles: np.ndarray, inner: np.ndarray
) -> Part:
    x, y, z = positions.T
    skin = np.asarray(style.skin, dtype=float)
    blush = np.asarray(style.blush, dtype=float)
    cheeks = np.exp(-(((np.abs(x) - 0.036) / 0.017) ** 2) - ((y - 1.626) / 0.016) ** 2)
    cheeks *= smoothstep(0.02, 0.06, z)
    colors = skin + 0.65 * cheeks[:, None] * (blush - skin)
    colors = colors * (1.0 - style.stubble * _stubble(positions)[:, None] * STUBBLE_SHADE)
    nostrils = np.exp(-(((np.abs(x) - 0.0062) / 0.0028) ** 2) - ((y - 1.6152) / 0.0017) ** 2)
    occlusion = 1.0 - 0.75 * nostrils * smoothstep(0.08, 0.095, z)
    # the light reaches neither into the nostrils nor the creases around the nose's wings:
    # darker there in every light, so the nose reads from the front under soft lighting
    alar = np.exp(-(((np.abs(x) - 0.0165) / 0.0022) ** 2) - ((y - 1.6215) / 0.0055) ** 2)
    shade = 1.0 - 0.45 * nostrils * smoothstep(0.08, 0.095, z) - 0.12 * alar
    # the eyes sit in sockets: the fold above the upper lid and the inner corners beside the
    # nose's bridge lie in shadow, so the eye region has depth from the front
    fold = np.exp(-(((np.abs(x) - 0.033) / 0.013) ** 2) - ((y - 1.6735) / 0.0045) ** 2)
    inner_corner = np.exp(-(((np.abs(x) - 0.0175) / 0.0045) ** 2) - ((y - 1.663) / 0.006) ** 2)
    shade -= 0.1 * fold + 0.1 * inner_corner
    # and the nose stands out of the face: its sides darker than its ridge
    nose_sides = np.exp(-(((np.abs(x) - 0.0105) / 0.0032) ** 2) - ((y - 1.646) / 0.013) ** 2)
    ridge = np.exp(-((x / 0.0035) ** 2) - ((y - 1.645) / 0.014) ** 2)
    shade += 0.03 * ridge - 0.08 * nose_sides
    occlusion *= 1.0 - 0.25 * fold - 0.2 * inner_corner
    colors = colors * shade[:, None]
    depth_in = np.where(
        inner != 0, np.abs(z - landmarks.skin_z(x, np.full_like(x, landmarks.MOUTH_Y))), 0.0
    )
    occlusion *= 1.0 - 0.8 * smoothstep(0.0, 0.009, depth_in)
    seam = np.exp(-(((y - landmarks.MOUTH_Y) / 0.0009) ** 2)) * (
        np.abs(x) < landmarks.MOUTH_HALF_WIDTH + 0.002
    )
    occlusion *= 1.0 - 0.35 * seam
    n = len(positions)
    part = Part(
        positions,
        triangles,
        colors,
        Material.LIP,
        np.zeros((n, 4), dtype=np.int32),
        np.zeros((n, 4)),
        deformable=True,
        occlusion=occlusion,
    )
    # the shader draws the lips' red from the rest position, crisper than the tessellation
    part.aux[:, 0] = np.where(inner != 0, 1.0, np.where(z > 0.05, 0.0, -1.0))
    part.aux[:, 1], part.aux[:, 2] = x, y
    return part
