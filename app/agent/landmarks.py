"""Where the agent's facial features sit, and the FAPU distances derived from them (metres).

The head is described by smooth profiles of height ``y``: half-width, front and back depth of the
skull, plus feature relief (nose, brows, lips, chin) added in front. Everything that needs the
skin surface (eyebrows, hair, FAP regions) evaluates the same functions.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from scipy.interpolate import CubicSpline

EYE_Y: Final[float] = 1.662
EYE_X: Final[float] = 0.032
EYE_Z: Final[float] = 0.057
NOSE_BOTTOM_Y: Final[float] = 1.613
MOUTH_Y: Final[float] = 1.594
MOUTH_HALF_WIDTH: Final[float] = 0.0245
HEAD_TOP_Y: Final[float] = 1.792
HEAD_BOTTOM_Y: Final[float] = 1.542
IRIS_DIAMETER: Final[float] = 0.0112

FAPU_METRES: Final[dict[str, float]] = {
    "MNS": (NOSE_BOTTOM_Y - MOUTH_Y) / 1024,
    "MW": 2 * MOUTH_HALF_WIDTH / 1024,
    "ENS": (EYE_Y - NOSE_BOTTOM_Y) / 1024,
    "ES": 2 * EYE_X / 1024,
    "IRISD": IRIS_DIAMETER / 1024,
}
"""Metres per FAPU (each FAPU is a face distance / 1024, ISO/IEC 14496-2)."""

SUPERELLIPSE: Final[float] = 2.5
"""Exponent of the skull's horizontal cross-section: flatter in front than an ellipse."""

# (height, value) knots; smooth cubic profiles through them keep the shading free of bands.
_WIDTH = (
    (1.542, 0.0), (1.546, 0.02), (1.553, 0.034), (1.566, 0.0505), (1.585, 0.064),
    (1.61, 0.0715), (1.64, 0.0748), (1.67, 0.0762), (1.70, 0.0765), (1.73, 0.0742),
    (1.755, 0.067), (1.775, 0.053), (1.787, 0.032), (1.792, 0.0),
)  # fmt: skip
_FRONT = (
    (1.542, 0.0), (1.545, 0.032), (1.551, 0.058), (1.559, 0.072), (1.571, 0.079),
    (1.585, 0.0835), (1.60, 0.085), (1.62, 0.0845), (1.645, 0.0805), (1.665, 0.0795),
    (1.69, 0.0825), (1.715, 0.081), (1.74, 0.0735), (1.762, 0.059), (1.78, 0.037),
    (1.792, 0.0),
)  # fmt: skip
_BACK = (
    (1.542, 0.0), (1.552, 0.030), (1.57, 0.055), (1.60, 0.075), (1.64, 0.092),
    (1.68, 0.100), (1.72, 0.099), (1.75, 0.089), (1.775, 0.066), (1.792, 0.0),
)  # fmt: skip


def _profile(knots: tuple[tuple[float, float], ...]) -> CubicSpline:
    heights, values = np.array(knots).T
    return CubicSpline(heights, values, bc_type="natural")


_width, _front, _back = _profile(_WIDTH), _profile(_FRONT), _profile(_BACK)
HEAD_Z0: Final[float] = -0.005
"""Depth of the skull's vertical axis."""


def half_width(y: np.ndarray) -> np.ndarray:
    """Skull half-width at height ``y`` [same shape]."""
    return np.maximum(_width(np.clip(y, HEAD_BOTTOM_Y, HEAD_TOP_Y)), 0.0)


def front_depth(y: np.ndarray) -> np.ndarray:
    """Skull depth in front of its axis at height ``y`` (the face's midline, without relief)."""
    return np.maximum(_front(np.clip(y, HEAD_BOTTOM_Y, HEAD_TOP_Y)), 0.0)


def back_depth(y: np.ndarray) -> np.ndarray:
    return np.maximum(_back(np.clip(y, HEAD_BOTTOM_Y, HEAD_TOP_Y)), 0.0)


def _bump(  # noqa: PLR0917 -- a Gaussian bump reads best as centre and spread in order
    x: np.ndarray, y: np.ndarray, cx: float, cy: float, sx: float, sy: float
) -> np.ndarray:
    return np.exp(-(((x - cx) / sx) ** 2) - ((y - cy) / sy) ** 2)


def _pair(  # noqa: PLR0917 -- as _bump, mirrored about x = 0
    x: np.ndarray, y: np.ndarray, cx: float, cy: float, sx: float, sy: float
) -> np.ndarray:
    return _bump(x, y, cx, cy, sx, sy) + _bump(x, y, -cx, cy, sx, sy)


def nose_relief(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Forward relief of the nose (m) at ``(x, y)``."""
    along = np.clip((1.676 - y) / (1.676 - 1.628), 0.0, 1.0)
    # a soft, slightly upturned nose: a low ridge ending in a round tip
    ridge_height = 0.003 + 0.0125 * along**1.6
    ridge_width = 0.0068 + 0.0042 * along
    ridge = ridge_height * np.exp(-((x / ridge_width) ** 2)) * _window(y, 1.624, 1.68, 0.006)
    tip = 0.0098 * _bump(x, y, 0.0, 1.6295, 0.0108, 0.0088)
    wings = 0.0085 * _pair(x, y, 0.0118, 1.6205, 0.0064, 0.006)
    columella = 0.006 * _bump(x, y, 0.0, 1.6165, 0.005, 0.0042)
    return ridge + tip + wings + columella


def _window(y: np.ndarray, low: float, high: float, soft: float) -> np.ndarray:
    """1 between ``low`` and ``high``, with smooth edges ``soft`` wide."""
    rise = np.clip((y - low + soft) / (2 * soft), 0.0, 1.0)
    fall = np.clip((high + soft - y) / (2 * soft), 0.0, 1.0)
    return rise * rise * (3 - 2 * rise) * fall * fall * (3 - 2 * fall)


def upper_lip_border(x: np.ndarray) -> np.ndarray:
    """Height of the upper lip's vermilion border above the mouth line (m), with a cupid's bow."""
    t = np.clip(np.abs(x) / (MOUTH_HALF_WIDTH + 0.001), 0.0, 1.0)
    bow = 0.0012 * np.exp(-(((np.abs(x) - 0.0045) / 0.003) ** 2)) - 0.0007 * np.exp(
        -((x / 0.0022) ** 2)
    )
    return (0.0078 * (1 - t**2) ** 0.55 + bow) * (t < 1)


def lower_lip_border(x: np.ndarray) -> np.ndarray:
    """Depth of the lower lip's vermilion border below the mouth line (m)."""
    t = np.clip(np.abs(x) / (MOUTH_HALF_WIDTH - 0.001), 0.0, 1.0)
    return 0.0098 * (1 - t**2) ** 0.7


def lip_relief(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Forward relief of the lips, philtrum, chin and mouth corners (m)."""
    across = np.clip(1 - (x / (MOUTH_HALF_WIDTH + 0.004)) ** 2, 0.0, 1.0)
    upper = 0.0052 * across**0.8 * _bump(0 * x, y, 0.0, MOUTH_Y + 0.0042, 1.0, 0.0042)
    lower = 0.0062 * across**0.8 * _bump(0 * x, y, 0.0, MOUTH_Y - 0.0050, 1.0, 0.0050)
    seam = -0.0018 * across * _bump(0 * x, y, 0.0, MOUTH_Y, 1.0, 0.0011)
    philtrum = -0.0008 * _bump(x, y, 0.0, 1.6065, 0.0028, 0.004)
    sulcus = -0.0026 * _bump(x, y, 0.0, 1.578, 0.016, 0.0040)
    chin = 0.0048 * _bump(x, y, 0.0, 1.566, 0.016, 0.009)
    corners = -0.0035 * _pair(x, y, MOUTH_HALF_WIDTH + 0.002, MOUTH_Y + 0.0005, 0.0045, 0.005)
    muzzle = 0.0035 * _bump(x, y, 0.0, 1.598, 0.03, 0.02)
    return upper + lower + seam + philtrum + sulcus + chin + corners + muzzle


def face_relief(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """All forward relief of the face (m) at ``(x, y)``: nose, lips, brows, sockets, cheeks."""
    sockets = -0.0085 * _pair(x, y, EYE_X + 0.001, EYE_Y + 0.001, 0.0150, 0.0100)
    brows = 0.0042 * _pair(x, y, 0.03, 1.691, 0.022, 0.0085)
    nasion = -0.002 * _bump(x, y, 0.0, 1.675, 0.01, 0.008)
    cheekbones = 0.005 * _pair(x, y, 0.043, 1.637, 0.017, 0.015)
    # full, round cheeks (the apples that a smile pushes up)
    cheeks = 0.0062 * _pair(x, y, 0.034, 1.614, 0.018, 0.017)
    return nose_relief(x, y) + lip_relief(x, y) + sockets + brows + nasion + cheekbones + cheeks


def frontness(cos_theta: np.ndarray) -> np.ndarray:
    """How much face relief applies at a longitude (1 in front, 0 from the sides back)."""
    t = np.clip((cos_theta - 0.25) / 0.6, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def skull_point(theta: np.ndarray, y: np.ndarray, *, inflate: float = 0.0) -> np.ndarray:
    """Skull surface (without relief) at longitude ``theta`` (0 = front, +π/2 = agent's left).

    Returns positions [shape=theta.shape + (3,)]; ``inflate`` pushes the surface outwards (m).
    """
    s, c = np.sin(theta), np.cos(theta)
    exponent = 2.0 / SUPERELLIPSE
    ss = np.sign(s) * np.abs(s) ** exponent
    cc = np.sign(c) * np.abs(c) ** exponent
    depth = np.where(c >= 0, front_depth(y), back_depth(y))
    x = (half_width(y) + inflate) * ss
    z = HEAD_Z0 + (depth + inflate) * cc
    return np.stack([x, y, z], axis=-1)


def skin_point(theta: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Skin surface: the skull plus the face relief in front [shape=theta.shape + (3,)]."""
    point = skull_point(theta, y)
    relief = face_relief(point[..., 0], y) * frontness(np.cos(theta))
    point[..., 2] += relief
    return point


def skin_z(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Depth of the skin in front of the face at ``(x, y)`` (inverts the cross-section)."""
    width = np.maximum(half_width(y), 1e-6)
    sin_theta = np.clip(np.abs(x) / width, 0.0, 1.0) ** (SUPERELLIPSE / 2)
    theta = np.sign(x) * np.arcsin(sin_theta)
    return skin_point(theta, y)[..., 2]
