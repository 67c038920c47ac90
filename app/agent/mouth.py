"""Inside the mouth: the cavity, upper and lower teeth with gums, and the tongue."""

from __future__ import annotations

import numpy as np

from app.agent import landmarks
from app.agent.mesh import Material, Part, ellipsoid, grid_part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX
from app.agent.style import Style

_TOOTH_WIDTHS = (0.0085, 0.0066, 0.0076, 0.0070, 0.0068, 0.0095)
"""Crown widths from the midline back (m): incisors, canine, premolars, a molar."""


def _follow_jaw(part: Part, weight: np.ndarray) -> Part:
    part.joints[:, 0] = JOINT_INDEX["skullbase"]
    part.joints[:, 1] = JOINT_INDEX["jaw"]
    part.weights[:, 0] = 1.0 - weight
    part.weights[:, 1] = weight
    return part


def _mouth_shell(style: Style, centre: tuple[float, float, float],
                 radii: tuple[float, float, float], around: int, rows: int) -> Part:  # fmt: skip
    """A closed, dark ellipsoid inside the mouth; its lower half follows the jaw."""
    part = grid_part(
        ellipsoid(centre, radii), np.linspace(-np.pi, np.pi, around)[:-1],
        np.linspace(np.pi / 2, -np.pi / 2, rows),
        color=style.mouth, material=Material.MOUTH, joint=0, wrap=True,
    )  # fmt: skip
    y, z = part.positions[:, 1], part.positions[:, 2]
    part.occlusion = 0.25 + 0.75 * smoothstep(0.03, 0.08, z)
    return _follow_jaw(part, smoothstep(landmarks.MOUTH_Y + 0.004, landmarks.MOUTH_Y - 0.004, y))


def build_cavity(style: Style) -> Part:
    """A dark shell lining the mouth; its lower half follows the jaw."""
    # wider than the mouth at rest, so stretched corners still look into the mouth
    return _mouth_shell(style, (0.0, landmarks.MOUTH_Y - 0.003, 0.04), (0.029, 0.017, 0.03), 21, 12)


def build_pocket(side: str, style: Style) -> Part:
    """The inside of one cheek, behind the mouth's corner and beside the last teeth.

    A laugh stretches the corners past the cavity's narrow front: there the inside of the head
    (the hair's underside) would show, grey or brown, instead of the mouth's dark red.
    """
    sign = 1.0 if side == "l" else -1.0
    # beside and behind the last teeth, so a three-quarter view still sees them past the corner
    centre = (sign * 0.035, landmarks.MOUTH_Y + 0.002, 0.05)
    return _mouth_shell(style, centre, (0.0095, 0.014, 0.013), 13, 8)


def _tooth_shading(arc: np.ndarray) -> np.ndarray:
    """1 on a crown, darker in the gaps between teeth, for arc length from the midline (m)."""
    boundaries = np.concatenate([[0.0], np.cumsum(_TOOTH_WIDTHS)])
    distance = np.min(np.abs(np.abs(arc)[..., None] - boundaries), axis=-1)
    return 1.0 - 0.45 * np.exp(-((distance / 0.0007) ** 2))


def build_teeth(style: Style, *, upper: bool) -> Part:
    """One dental arch: crowns rising from pink gums, seen through the lips when they part."""
    half_angle, radius = 1.05, (0.0235 if upper else 0.0205)
    front = landmarks.skin_z(np.array(0.0), np.array(landmarks.MOUTH_Y)) - (
        0.0115 if upper else 0.0132
    )
    angle = np.linspace(-half_angle, half_angle, 45)
    arc = angle * radius
    sign = 1.0 if upper else -1.0
    edge_y = landmarks.MOUTH_Y + (-0.0012 if upper else -0.0048)
    gum_y = edge_y + sign * 0.0105
    # cross-section: (height fraction from the edge to the gum, depth behind the front face)
    profile = ((1.15, 0.0035), (1.0, 0.0), (0.7, -0.0004), (0.25, 0.0), (0.0, 0.0009),
               (-0.02, 0.0028), (0.3, 0.0052), (1.0, 0.0065), (1.15, 0.0075))  # fmt: skip
    rows = []
    for height, depth in profile:
        y = edge_y + sign * height * (gum_y - edge_y) + np.zeros_like(angle)
        r = radius + depth
        x = r * np.sin(angle) * 1.05
        z = front - depth - radius * (1.0 - np.cos(angle)) * 1.1
        rows.append(np.stack([x, y, z], -1))
    grid = np.stack(rows)
    positions = grid.reshape(-1, 3)
    triangles = grid_triangles(*grid.shape[:2])
    heights = np.repeat([h for h, _ in profile], len(angle))
    gum = smoothstep(0.78, 0.95, heights)
    shade = np.tile(_tooth_shading(arc), len(profile))
    colors = (1 - gum)[:, None] * np.asarray(style.teeth) * shade[:, None] + gum[
        :, None
    ] * np.asarray(style.gums)
    back = np.tile(np.abs(angle), len(profile))
    # The lips shade the teeth from every light, and the back teeth lie in the mouth's shadow:
    # warm, the mouth's own dark red, never grey where a wide laugh shows them past the corners.
    occlusion = 1.0 - 0.5 * smoothstep(0.3, 1.0, back)
    colors *= (0.85 - 0.2 * smoothstep(0.25, 0.8, back))[:, None]
    shadow = smoothstep(0.6, 1.05, back)[:, None]
    in_shadow = 0.3 * np.asarray(style.teeth) * (1.0, 0.8, 0.72) + 0.35 * np.asarray(style.mouth)
    colors = (1 - shadow) * colors + shadow * in_shadow
    n = len(positions)
    part = Part(
        positions, triangles, colors, Material.TEETH,
        np.zeros((n, 4), dtype=np.int32), np.zeros((n, 4)), occlusion=occlusion,
    )  # fmt: skip
    return _follow_jaw(part, np.full(n, 0.0 if upper else 1.0))


def build_tongue(style: Style) -> Part:
    # low behind the lower teeth, so their edge shows when the jaw drops
    surface = ellipsoid((0.0, landmarks.MOUTH_Y - 0.0135, 0.048), (0.0165, 0.0062, 0.02))
    part = grid_part(
        surface, np.linspace(-np.pi, np.pi, 17)[:-1], np.linspace(np.pi / 2, -np.pi / 2, 9),
        color=style.tongue, material=Material.MOUTH, joint=0, wrap=True,
    )  # fmt: skip
    part.occlusion = 0.35 + 0.65 * smoothstep(0.045, 0.078, part.positions[:, 2])
    return _follow_jaw(part, np.ones(len(part.positions)))
