"""Eyes, eyelids with lashes, and eyebrows.

Each eyeball is a sphere whose poles lie on the gaze axis, so the iris and pupil (drawn by the
shader from the direction stored per vertex) fall on rings of the tessellation. The eyelids are
thin shells just outside the eyeball that rotate about its centre to blink and squint; their
rest and closed edge angles are :data:`UPPER_REST`, :data:`LOWER_REST` and :data:`CLOSED`.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from app.agent import landmarks
from app.agent.mesh import Material, Part, grid_part, smoothstep
from app.agent.skeleton import EYE_RADIUS, JOINT_INDEX, JOINTS
from app.agent.style import Style

UPPER_REST: Final[float] = np.radians(30.0)
"""Elevation of the upper lid's edge above the eye centre at rest (rad)."""
LOWER_REST: Final[float] = np.radians(-31.0)
CLOSED: Final[float] = np.radians(-9.0)
"""Where the lids meet when the eye is closed (rad)."""
CORNER: Final[float] = np.radians(78.0)
"""Horizontal angle of the eye corners from the gaze axis."""


def eye_centre(side: str) -> np.ndarray:
    return np.array(JOINTS[JOINT_INDEX[f"{side}_eye"]].position)


def build_eyeball(side: str, style: Style) -> Part:
    """A sphere about the gaze axis (+z) with a slight corneal bulge over the iris."""
    centre = eye_centre(side)

    def surface(around: np.ndarray, polar: np.ndarray) -> np.ndarray:
        bulge = 1.0 + 0.045 * np.cos(np.minimum(polar / 0.5, 1.0) * np.pi / 2) ** 2
        radius = EYE_RADIUS * bulge
        direction = np.stack(
            [np.sin(polar) * np.cos(around), np.sin(polar) * np.sin(around), np.cos(polar)], -1
        )
        return centre + radius[..., None] * direction

    # the iris is drawn per pixel from the direction, so the rings need not follow its edge
    polar = np.concatenate([np.linspace(0.0, 0.62, 8)[:-1], np.linspace(0.62, np.pi, 7)])
    around = np.linspace(0.0, 2 * np.pi, 21)[:-1]
    part = grid_part(
        surface, around, polar, color=style.sclera, material=Material.EYE,
        joint=JOINT_INDEX[f"{side}_eye"], wrap=True,
    )  # fmt: skip
    part.aux = part.positions - centre
    return part


def lid_edge(angle: np.ndarray, *, upper: bool, outward: float) -> np.ndarray:
    """Elevation (rad) of a lid's edge at horizontal ``angle`` from the gaze axis.

    ``outward`` is +1 for the left eye (its outer corner towards +x), -1 for the right; the
    outer corner sits slightly higher, a friendly tilt.
    """
    t = np.clip(angle / CORNER, -1.0, 1.0)
    tilt = np.radians(4.0) * (outward * t + 1.0) / 2.0
    if upper:
        return UPPER_REST * (1.0 - t**2) ** 0.7 + tilt - np.radians(2.0) * t**2
    return LOWER_REST * (1.0 - t**2) ** 0.9 + tilt * 0.6 - np.radians(2.0) * t**2


def _shell(side: str, *, upper: bool, radius: float) -> np.ndarray:
    """Lid shell grid [shape=(rows, cols, 3)], rows from the edge outwards."""
    centre = eye_centre(side)
    outward = 1.0 if side == "l" else -1.0
    angle = np.linspace(-CORNER, CORNER, 23)
    edge = lid_edge(angle, upper=upper, outward=outward)
    far = np.radians(62.0) * (1 if upper else -1)
    t = np.array([0.0, 0.06, 0.18, 0.35, 0.6, 1.0])[:, None]
    elevation = edge[None, :] + t * (far - edge[None, :])
    # the shell wraps a little further around the eye than its corners so no gap shows there
    horizontal = angle[None, :] * (1.0 + 0.12 * t)
    direction = np.stack(
        [
            np.cos(elevation) * np.sin(horizontal),
            np.sin(elevation),
            np.cos(elevation) * np.cos(horizontal),
        ],
        -1,
    )
    return centre + radius * direction


def build_lid(side: str, *, upper: bool, style: Style) -> Part:
    """One eyelid: its shell, the rounded margin down to the eyeball and, above, the lashes."""
    centre = eye_centre(side)
    radius = EYE_RADIUS * (1.085 if upper else 1.06)
    shell = _shell(side, upper=upper, radius=radius)
    edge = shell[0]
    margin = centre + (edge - centre) * (EYE_RADIUS * 1.005 / radius)
    rows = [margin, 0.5 * (margin + edge) + 0.25 * (edge - centre) * 0.05, *shell]
    grid = np.stack(rows)
    n_rows, n_cols = grid.shape[:2]
    positions = grid.reshape(-1, 3)
    from app.agent.mesh import grid_triangles

    triangles = grid_triangles(n_rows, n_cols)
    if upper:
        triangles = triangles[:, ::-1]
    colors = np.broadcast_to(np.asarray(style.skin), (len(positions), 3)).copy()
    darkness = np.zeros((n_rows, n_cols))
    darkness[:3] = np.array([0.85, 0.7, 0.35] if upper else [0.5, 0.35, 0.1])[:, None]
    colors = colors * (1 - darkness.reshape(-1, 1)) + darkness.reshape(-1, 1) * np.asarray(
        style.lashes
    )
    joint = JOINT_INDEX[f"{side}_{'upper' if upper else 'lower'}_lid"]
    n = len(positions)
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = joint
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    occlusion = np.ones(n)
    occlusion[: 2 * n_cols] = 0.55
    return Part(positions, triangles, colors, Material.SKIN, joints, weights, occlusion=occlusion)


LASH_LENGTH: Final[dict[str, float]] = {"female": 0.0036, "male": 0.0027}
"""Length of the upper lashes at their longest (m), by style."""


def build_lashes(side: str, style: Style) -> Part:
    """Upper lashes: a dark fringe that leaves the lid's edge forwards and curls up."""
    centre = eye_centre(side)
    radius = EYE_RADIUS * 1.085
    edge = _shell(side, upper=True, radius=radius)[0]
    outward = edge - centre
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    across = np.linspace(-1.0, 1.0, len(edge))
    # longest towards the outer corner; a female's lashes longer, so they read at 1280×720
    longest = LASH_LENGTH[style.name]
    length = (
        longest * (1.0 - np.abs(across) ** 3) * (1.0 + 0.3 * (across * (1 if side == "l" else -1)))
    )
    up = np.array([0.0, 1.0, 0.0])
    rows = [edge - 0.0004 * outward]
    for t in (0.5, 1.0):
        rows.append(edge + length[:, None] * (t * 0.9 * outward + t * t * 0.7 * up))
    grid = np.stack(rows)
    from app.agent.mesh import grid_triangles

    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(*grid.shape[:2])
    n = len(positions)
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = JOINT_INDEX[f"{side}_upper_lid"]
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    colors = np.broadcast_to(np.asarray(style.lashes), (n, 3)).copy()
    return Part(positions, triangles, colors, Material.BROW, joints, weights)


def build_brow(side: str, style: Style) -> Part:
    """An eyebrow lying on the skin, thick at its head and tapering to its tail."""
    sign = 1.0 if side == "l" else -1.0
    along = np.linspace(0.0, 1.0, 34)
    across = np.linspace(-1.0, 1.0, 5)
    x = sign * (0.0125 + 0.045 * along)
    # a soft, gently arched brow: friendly rather than stern or surprised; a heavier brow
    # is straighter and sits a little lower
    heavier = style.brow_weight - 1.0
    arch = 0.0045 - 0.004 * heavier
    centre_y = (
        1.6885
        - 0.001 * heavier
        + arch * np.sin(np.pi * np.clip(along / 1.25, 0, 1)) ** 1.2
        - 0.002 * along
    )
    height = (
        style.brow_weight
        * (0.0041 * (1 - along) + 0.0017 * along)
        * (1 - (1 - smoothstep(0.0, 0.12, along)) * 0.4)
    )
    xx = np.broadcast_to(x, (len(across), len(along)))
    yy = (
        centre_y[None, :]
        + across[:, None] * height[None, :]
        - 0.0008 * across[:, None] * (1 - along)
    )
    zz = landmarks.skin_z(xx, yy) + 0.0007 + 0.00025 * (1 - across[:, None] ** 2)
    grid = np.stack([xx, yy, zz], -1)
    from app.agent.mesh import grid_triangles

    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(len(across), len(along))
    if sign < 0:
        triangles = triangles[:, ::-1]
    n = len(positions)
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = JOINT_INDEX["skullbase"]
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    # hairs: darker strokes along the brow, and a softer, skin-tinted edge
    strokes = 0.12 * np.sin(along[None, :] * 97.0 + across[:, None] * 2.3) ** 2
    fade = 1.0 - 0.4 * (np.abs(across[:, None]) ** 2) - strokes
    # the brow's head starts softly, as sparse hairs do, rather than with a cut end
    fade = fade * (0.45 + 0.55 * smoothstep(0.0, 0.14, along))[None, :]
    colors = np.asarray(style.brows) * fade.reshape(-1, 1) + (1 - fade.reshape(-1, 1)) * np.asarray(
        style.skin
    )
    return Part(positions, triangles, colors, Material.BROW, joints, weights, deformable=True)
