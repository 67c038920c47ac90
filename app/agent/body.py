"""Neck, torso with shoulders, and upper arms in a crew-neck top, skinned to H-Anim joints."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator

from app.agent.mesh import Material, Part, grid_part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX, REST_POSITIONS, blend_weights
from app.agent.style import Style

SPINE_LEVELS = [(1.05, "vl2"), (1.2, "vt10"), (1.3, "vt6"), (1.39, "vt3")]
NECK_LEVELS = [(1.47, "vt3"), (1.52, "vc4"), (1.575, "skullbase")]
NECK_RADII = (0.056, 0.051)


def _neck_centre_z(y: np.ndarray) -> np.ndarray:
    return -0.022 + 0.2 * (y - 1.42)


def neck_scale(style: Style, y: np.ndarray) -> np.ndarray:
    """Factor on the neck's radii at height ``y``: the style's, down to where the neck enters
    the top (the neck's base stays inside every torso)."""
    return 1.0 + (style.neck - 1.0) * smoothstep(1.47, 1.53, y)


def build_neck(style: Style) -> Part:
    def surface(u: np.ndarray, y: np.ndarray) -> np.ndarray:
        rx, rz = (neck_scale(style, y) * r for r in NECK_RADII)
        # narrower where it enters the head, so it stays inside the jaw's curve
        taper = 1.0 - 0.05 * smoothstep(1.44, 1.53, y) - 0.12 * smoothstep(1.54, 1.585, y)
        return np.stack([rx * taper * np.sin(u), y, _neck_centre_z(y) + rz * taper * np.cos(u)], -1)

    part = grid_part(
        surface, np.linspace(-np.pi, np.pi, 29)[:-1], np.linspace(1.59, 1.47, 9),
        color=style.skin, material=Material.SKIN, joint=0, wrap=True,
    )  # fmt: skip
    part.joints, part.weights = blend_weights(part.positions[:, 1], NECK_LEVELS)
    # under the jaw the neck is in shadow
    front = np.maximum(np.cos(np.arctan2(part.positions[:, 0], part.positions[:, 2] + 0.02)), 0)
    part.occlusion = 1.0 - 0.35 * front * smoothstep(1.52, 1.58, part.positions[:, 1])
    return part


# (height, half-width, half-depth, depth of the centre) from the waist to the neck's base: a
# rounded chest, shoulders that slope from the neck and round over the deltoids into the arms
_TORSO = (
    (1.08, 0.145, 0.092, -0.028), (1.20, 0.150, 0.100, -0.022), (1.30, 0.160, 0.106, -0.016),
    (1.36, 0.182, 0.100, -0.018), (1.405, 0.210, 0.086, -0.022), (1.44, 0.204, 0.074, -0.022),
    (1.466, 0.182, 0.066, -0.021), (1.487, 0.142, 0.062, -0.02), (1.503, 0.094, 0.061, -0.02),
    (1.514, 0.068, 0.063, -0.02),
)  # fmt: skip
_PROFILE = PchipInterpolator(np.array(_TORSO)[:, 0], np.array(_TORSO)[:, 1:])
TORSO_TOP = _TORSO[-1][0]


def _shoulder_share(y: np.ndarray) -> np.ndarray:
    """How much of a style's broader shoulders applies at height ``y``: the chest and shoulders,
    not the waist nor the neck's base."""
    return smoothstep(1.2, 1.38, y) * smoothstep(1.51, 1.47, y)


def _torso_section(u: np.ndarray, y: np.ndarray, shoulders: float = 1.0) -> np.ndarray:
    """Torso surface at longitude ``u`` (0 = front) and height ``y``, the shoulders' width
    times ``shoulders``."""
    width, depth, z_centre = np.moveaxis(_PROFILE(np.clip(y, 1.08, TORSO_TOP)), -1, 0)
    width = width * (1.0 + (shoulders - 1.0) * _shoulder_share(y))
    # a soft rounded rectangle: fuller than an ellipse, without corners
    power = 0.85
    sx = np.sign(np.sin(u)) * np.abs(np.sin(u)) ** power
    sz = np.sign(np.cos(u)) * np.abs(np.cos(u)) ** power
    # the chest is fuller in front than the back
    sz = np.where(sz > 0, sz * 1.06, sz * 0.94)
    # near the neck the section becomes the neck's ellipse around its axis
    neck = smoothstep(1.485, TORSO_TOP, y)
    z_centre = (1 - neck) * z_centre + neck * _neck_centre_z(y)
    return np.stack([width * sx, y, z_centre + depth * sz], -1)


def build_torso(style: Style) -> Part:
    rows = np.concatenate([np.linspace(1.08, 1.35, 7)[:-1], np.linspace(1.35, TORSO_TOP, 14)])
    part = grid_part(
        lambda u, y: _torso_section(u, y, style.shoulders),
        np.linspace(-np.pi, np.pi, 41)[:-1],
        rows[::-1],
        color=style.top, material=Material.CLOTH, joint=0, wrap=True,
    )  # fmt: skip
    _skin_torso(part)
    folds = 1.0 - 0.06 * np.sin(part.positions[:, 0] * 90.0) ** 2 * smoothstep(
        1.3, 1.1, part.positions[:, 1]
    )
    part.colors *= folds[:, None]
    return part


def _skin_torso(part: Part) -> None:
    x, y = part.positions[:, 0], part.positions[:, 1]
    joints, weights = blend_weights(y, SPINE_LEVELS)
    shoulder = smoothstep(0.07, 0.15, np.abs(x)) * smoothstep(1.35, 1.45, y)
    neck = smoothstep(1.488, 1.512, y) * 0.5
    side = np.where(x >= 0, "l", "r")
    clavicle = np.array([JOINT_INDEX[f"{s}_acromioclavicular"] for s in side])
    weights[:, :2] *= (1.0 - shoulder - neck)[:, None]
    joints[:, 2], weights[:, 2] = clavicle, shoulder
    joints[:, 3], weights[:, 3] = JOINT_INDEX["vc4"], neck
    part.joints, part.weights = joints, weights


def build_arm(side: str, style: Style) -> Part:
    """An upper arm in a short sleeve, from the shoulder cap to just above the elbow."""
    sign = 1.0 if side == "l" else -1.0
    top = REST_POSITIONS[JOINT_INDEX[f"{side}_shoulder"]].copy()
    # broader shoulders carry the arms out with them (the joints stay: same rig)
    top[0] *= 1.0 + (style.shoulders - 1.0) * 0.92

    def surface(u: np.ndarray, t: np.ndarray) -> np.ndarray:
        radius = 0.048 - 0.01 * t + 0.005 * np.sin(np.pi * np.clip(t * 1.6, 0, 1))
        # the top of the arm rounds into the shoulder's deltoid
        centre_x = top[0] + sign * (-0.017 + 0.045 * t)
        centre_y = top[1] - 0.03 - 0.30 * t
        cap = np.sqrt(np.clip(1 - ((0.12 - t) / 0.12) ** 2, 0, 1))
        radius = np.where(t < 0.12, radius * np.maximum(cap, 0.05), radius)
        return np.stack(
            [centre_x + radius * np.sin(u), centre_y + 0 * u, top[2] + radius * 0.95 * np.cos(u)],
            -1,
        )

    t = np.concatenate([np.linspace(0.0, 0.12, 5)[:-1], np.linspace(0.12, 1.0, 9)])
    part = grid_part(
        surface, np.linspace(-np.pi, np.pi, 21)[:-1], t,
        color=style.top, material=Material.CLOTH, joint=JOINT_INDEX[f"{side}_shoulder"], wrap=True,
    )  # fmt: skip
    cap = smoothstep(0.15, 0.0, np.repeat(t, 20))
    part.joints[:, 1] = JOINT_INDEX[f"{side}_acromioclavicular"]
    part.weights[:, 0], part.weights[:, 1] = 1.0 - 0.5 * cap, 0.5 * cap
    return part


def build_collar(style: Style) -> Part:
    """The ribbed crew neckline where the neck leaves the top."""
    rx, rz = (neck_scale(style, np.array(TORSO_TOP)) * r for r in NECK_RADII)

    def surface(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        tube = 0.0055
        y = TORSO_TOP - 0.003 + tube * np.sin(v) * 0.9
        grow = tube * (1 + np.cos(v))
        return np.stack(
            [
                (rx + 0.004 + grow) * np.sin(u),
                y,
                _neck_centre_z(y) + (rz + 0.004 + grow) * np.cos(u),
            ],
            -1,
        )

    part = grid_part(
        surface, np.linspace(-np.pi, np.pi, 33)[:-1], np.linspace(np.pi, -np.pi / 2, 6),
        color=np.asarray(style.top) * 0.82, material=Material.CLOTH, joint=0, wrap=True,
    )  # fmt: skip
    part.joints, part.weights = blend_weights(part.positions[:, 1], NECK_LEVELS[:2])
    return part


__all__ = ["build_arm", "build_collar", "build_neck", "build_torso", "grid_triangles"]
