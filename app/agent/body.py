"""Neck, torso with shoulders, and upper arms in a crew-neck top, skinned to H-Anim joints."""

from __future__ import annotations

import numpy as np

from app.agent.mesh import Material, Part, grid_part, grid_triangles, smoothstep
from app.agent.skeleton import JOINT_INDEX, REST_POSITIONS, blend_weights
from app.agent.style import Style

SPINE_LEVELS = [(1.05, "vl2"), (1.2, "vt10"), (1.3, "vt6"), (1.39, "vt3")]
NECK_LEVELS = [(1.45, "vt3"), (1.51, "vc4"), (1.575, "skullbase")]
NECK_RADII = (0.054, 0.049)


def _neck_centre_z(y: np.ndarray) -> np.ndarray:
    return -0.022 + 0.2 * (y - 1.42)


def build_neck(style: Style) -> Part:
    def surface(u: np.ndarray, y: np.ndarray) -> np.ndarray:
        rx, rz = NECK_RADII
        taper = 1.0 - 0.08 * smoothstep(1.44, 1.55, y)
        return np.stack([rx * taper * np.sin(u), y, _neck_centre_z(y) + rz * taper * np.cos(u)], -1)

    part = grid_part(
        surface, np.linspace(-np.pi, np.pi, 33)[:-1], np.linspace(1.60, 1.40, 12),
        color=style.skin, material=Material.SKIN, joint=0, wrap=True,
    )  # fmt: skip
    part.joints, part.weights = blend_weights(part.positions[:, 1], NECK_LEVELS)
    # under the jaw the neck is in shadow
    front = np.maximum(np.cos(np.arctan2(part.positions[:, 0], part.positions[:, 2] + 0.02)), 0)
    part.occlusion = 1.0 - 0.35 * front * smoothstep(1.52, 1.58, part.positions[:, 1])
    return part


def _torso_section(u: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Torso surface: ``t`` from the waist (0) over the shoulders to the neckline (1)."""
    chest = t < 0.8
    s = np.clip(t / 0.8, 0.0, 1.0)
    y_body = 1.08 + s * (1.458 - 1.08) - 0.03 * smoothstep(0.85, 1.0, s) * np.abs(np.sin(u)) ** 6
    half_width = 0.145 + 0.03 * smoothstep(0.55, 0.95, s) + 0.012 * np.sin(np.pi * s)
    depth = (
        0.095
        + 0.012 * np.sin(np.pi * np.clip(s * 1.2 - 0.1, 0, 1))
        - 0.02 * smoothstep(0.85, 1.0, s)
    )
    k = np.clip((t - 0.8) / 0.2, 0.0, 1.0)
    rx, rz = NECK_RADII
    neck_width, neck_depth = rx + 0.013, rz + 0.013
    y_top = 1.458 + 0.042 * k**0.7
    width = np.where(chest, half_width, (1 - k**0.7) * half_width + k**0.7 * neck_width)
    deep = np.where(chest, depth, (1 - k**0.7) * depth + k**0.7 * neck_depth)
    y = np.where(chest, y_body, y_top)
    power = np.where(chest, 0.75, 0.75 + 0.25 * k)
    sx = np.sign(np.sin(u)) * np.abs(np.sin(u)) ** power
    sz = np.sign(np.cos(u)) * np.abs(np.cos(u)) ** power
    z_centre = np.where(chest, -0.03 + 0.01 * s, (1 - k) * -0.02 + k * _neck_centre_z(y))
    # the chest is fuller in front than the back
    sz = np.where(sz > 0, sz * 1.08, sz * 0.92)
    return np.stack([width * sx, y, z_centre + deep * sz], -1)


def build_torso(style: Style) -> Part:
    t = np.concatenate([np.linspace(0.0, 0.8, 16)[:-1], np.linspace(0.8, 1.0, 7)])[::-1]
    part = grid_part(
        _torso_section, np.linspace(-np.pi, np.pi, 49)[:-1], t,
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
    neck = smoothstep(1.475, 1.5, y) * 0.5
    side = np.where(x >= 0, "l", "r")
    clavicle = np.array([JOINT_INDEX[f"{s}_acromioclavicular"] for s in side])
    weights[:, :2] *= (1.0 - shoulder - neck)[:, None]
    joints[:, 2], weights[:, 2] = clavicle, shoulder
    joints[:, 3], weights[:, 3] = JOINT_INDEX["vc4"], neck
    part.joints, part.weights = joints, weights


def build_arm(side: str, style: Style) -> Part:
    """An upper arm in a short sleeve, from the shoulder cap to just above the elbow."""
    sign = 1.0 if side == "l" else -1.0
    top = REST_POSITIONS[JOINT_INDEX[f"{side}_shoulder"]]

    def surface(u: np.ndarray, t: np.ndarray) -> np.ndarray:
        radius = 0.047 - 0.009 * t + 0.006 * np.sin(np.pi * np.clip(t * 1.6, 0, 1))
        centre_x = top[0] + sign * (0.012 + 0.03 * t)
        centre_y = top[1] + 0.01 - 0.32 * t
        cap = np.sqrt(np.clip(1 - ((0.12 - t) / 0.12) ** 2, 0, 1))
        radius = np.where(t < 0.12, radius * np.maximum(cap, 0.05), radius)
        return np.stack(
            [centre_x + radius * np.sin(u), centre_y + 0 * u, top[2] + radius * 0.95 * np.cos(u)],
            -1,
        )

    t = np.concatenate([np.linspace(0.0, 0.12, 6)[:-1], np.linspace(0.12, 1.0, 12)])
    part = grid_part(
        surface, np.linspace(-np.pi, np.pi, 25)[:-1], t,
        color=style.top, material=Material.CLOTH, joint=JOINT_INDEX[f"{side}_shoulder"], wrap=True,
    )  # fmt: skip
    cap = smoothstep(0.15, 0.0, np.repeat(t, 24))
    part.joints[:, 1] = JOINT_INDEX[f"{side}_acromioclavicular"]
    part.weights[:, 0], part.weights[:, 1] = 1.0 - 0.5 * cap, 0.5 * cap
    return part


def build_collar(style: Style) -> Part:
    """The ribbed crew neckline where the neck leaves the top."""
    rx, rz = NECK_RADII

    def surface(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        tube = 0.0055
        y = 1.499 + tube * np.sin(v) * 0.9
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
        surface, np.linspace(-np.pi, np.pi, 41)[:-1], np.linspace(np.pi, -np.pi / 2, 8),
        color=np.asarray(style.top) * 0.82, material=Material.CLOTH, joint=0, wrap=True,
    )  # fmt: skip
    part.joints, part.weights = blend_weights(part.positions[:, 1], NECK_LEVELS[:2])
    return part


__all__ = ["build_arm", "build_collar", "build_neck", "build_torso", "grid_triangles"]
