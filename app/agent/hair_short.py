"""A short cut: one shell close to the skull, its edge along a hairline that leaves the ears free.

Each column of the shell runs from the crown down to the hairline at its longitude: the
forehead, the temples, sideburns in front of the ears, an arc over each ear, and the nape.
The shell thins to the skin at its edge, where the hair's colour fades into the skin's.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from scipy.interpolate import PchipInterpolator

from app.agent import landmarks
from app.agent.hair import hair_part
from app.agent.mesh import Part, smoothstep
from app.agent.style import Style

_HAIRLINE: Final = PchipInterpolator(
    [0.0, 0.35, 0.62, 0.9, 1.12, 1.28, 1.42, 1.52, 1.66, 1.86, 2.05, 2.3, 2.75, np.pi],
    [1.723, 1.726, 1.731, 1.712, 1.676, 1.634, 1.63,
     1.664, 1.684, 1.686, 1.668, 1.612, 1.58, 1.575],
)  # fmt: skip
"""Height of the hairline (m) against the longitude's magnitude (0 = forehead, π = nape)."""


def hairline(theta: np.ndarray) -> np.ndarray:
    """Height (m) of the short cut's lower edge at longitude ``theta`` (either side)."""
    return np.asarray(_HAIRLINE(np.abs(np.angle(np.exp(1j * theta)))))


def under_short_hair(positions: np.ndarray, *, margin: float = 0.008) -> np.ndarray:
    """Whether each point [shape=(N, 3)] lies more than ``margin`` (m) above the hairline, at
    its longitude on the skull (the angle :func:`~app.agent.landmarks.skull_point` takes)."""
    x, y, z = positions.T
    forward = z - landmarks.HEAD_Z0
    depth = np.where(forward >= 0, landmarks.front_depth(y), landmarks.back_depth(y))
    power = landmarks.SUPERELLIPSE / 2
    across = np.abs(x) / np.maximum(landmarks.half_width(y), 1e-6)
    along = np.abs(forward) / np.maximum(depth, 1e-6)
    theta = np.arctan2(np.sign(x) * across**power, np.sign(forward) * along**power)
    return y > hairline(theta) + margin


def build_short_hair(style: Style) -> Part:
    """The short cut's shell, skinned to the skull."""
    theta = np.linspace(-np.pi, np.pi, 73)[None, :]
    t = np.linspace(0.0, 1.0, 23)[:, None] ** 1.35
    top = landmarks.HEAD_TOP_Y
    y = top + t * (hairline(theta) - top)
    surface = landmarks.skin_point(theta + 0 * y, y)
    centre = np.stack([np.zeros_like(y), y - 0.02, np.full_like(y, landmarks.HEAD_Z0)], -1)
    outward = surface - centre
    outward /= np.maximum(np.linalg.norm(outward, axis=-1, keepdims=True), 1e-9)
    # fuller on top than at the sides, thinning to the skin at the hairline
    volume = 0.0035 + 0.0045 * smoothstep(1.70, 1.78, y)
    volume = volume * (1 - smoothstep(0.7, 1.0, t)) ** 0.8 + 0.0009
    grid = surface + volume[..., None] * outward
    rng = np.random.default_rng(5)
    strands = 1.0 + 0.06 * np.sin(theta * 260.0) + 0.04 * rng.standard_normal(theta.shape)
    edge = smoothstep(0.82, 1.0, t)
    shade = strands * (1.0 - 0.1 * smoothstep(1.7, 1.62, y)) * np.ones_like(y)
    part = hair_part(style, grid, shade, 0.75 + 0.25 * (1 - edge) * np.ones_like(theta))
    # the edge fades into the skin: a soft hairline rather than a painted cap
    fade = edge.repeat(theta.shape[1], axis=1).reshape(-1, 1) * 0.55
    part.colors = part.colors * (1 - fade) + fade * np.asarray(style.skin) * 0.8
    return part
