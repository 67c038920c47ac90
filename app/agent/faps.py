"""Face deformation by MPEG-4 FAPs: each FAP moves its feature point, and the skin around it
with a smooth region of influence, by one FAPU per unit (the smile's corner raise by
:data:`SMILE_GAIN`). The FAPs of a smile also carry the skin around along (:data:`SECONDARIES`):
the cheeks bunch up beside a deepening nasolabial fold.

The result is a displacement basis: for every FAP that deforms the skin, a displacement per
face vertex for a value of 1 (and the matching change of the vertex normal, linearised), so a
deformed face is ``rest + Σ value_k · basis_k``. Jaw opening (``open_jaw``), eyelids, eyeballs and
head rotation are rotations of joints instead (see :mod:`app.agent.pose`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

import numpy as np

from app.agent import landmarks
from app.agent.mesh import smoothstep, vertex_normals

Side = Literal["upper", "lower", "any", "brow", "cheek", "jaw"]
Contour = Literal["inner", "outer", "both"]


@dataclass(frozen=True, slots=True)
class Region:
    """Where one FAP acts: its feature point (x, y on the skin), direction and spread (m)."""

    x: float
    y: float
    direction: tuple[float, float, float]
    spread: tuple[float, float]
    side: Side
    unit: str
    contour: Contour = "both"
    """Lip FAPs come in pairs: the inner one moves the lips' inner contour (the mouth line
    and the inner lips), the ``_o`` one the outer contour (the vermilion border and the skin
    around), blended across the red of the lips, so equal values move the lips by that much
    once."""


@dataclass(frozen=True, slots=True)
class Secondary:
    """Skin that a FAP carries along beyond its feature point: an elongated bump.

    ``gain`` is its displacement as a fraction of the FAP's own; ``angle`` turns the bump's
    long axis (spread ``along``) from +x (rad).
    """

    x: float
    y: float
    direction: tuple[float, float, float]
    along: float
    across: float
    angle: float
    gain: float


def _mirror(region: Region) -> Region:
    dx, dy, dz = region.direction
    return Region(
        -region.x, region.y, (-dx, dy, dz), region.spread, region.side, region.unit,
        region.contour,
    )  # fmt: skip


def _mirror_secondary(bump: Secondary) -> Secondary:
    dx, dy, dz = bump.direction
    return Secondary(
        -bump.x, bump.y, (-dx, dy, dz), bump.along, bump.across, np.pi - bump.angle, bump.gain
    )


def _regions() -> dict[str, Region]:
    w, y0 = landmarks.MOUTH_HALF_WIDTH, landmarks.MOUTH_Y
    top, bottom = y0 + float(landmarks.upper_lip_border(np.array(0.0))), y0 - 0.0098
    left: dict[str, Region] = {
        "stretch_l_cornerlip": Region(w, y0, (1.0, 0.0, -0.4), (0.017, 0.011), "any", "MW"),
        "lower_t_lip_lm": Region(w / 2, y0, (0.0, -1.0, 0.0), (0.009, 0.008), "upper", "MNS"),
        "raise_b_lip_lm": Region(w / 2, y0, (0.0, 1.0, 0.0), (0.009, 0.010), "lower", "MNS"),
        # a smile pulls the corners up along the cheek, and back around the teeth
        "raise_l_cornerlip": Region(w, y0, (0.15, 1.0, -0.3), (0.016, 0.014), "any", "MNS"),
        "stretch_l_cornerlip_o": Region(w, y0, (1.0, 0.0, -0.4), (0.019, 0.014), "any", "MW"),
        "lower_t_lip_lm_o": Region(w / 2, top, (0.0, -1.0, 0.0), (0.01, 0.009), "upper", "MNS"),
        "raise_b_lip_lm_o": Region(w / 2, bottom, (0.0, 1.0, 0.0), (0.01, 0.01), "lower", "MNS"),
        "raise_l_cornerlip_o": Region(w, y0, (0.15, 1.0, -0.3), (0.018, 0.016), "any", "MNS"),
        "raise_l_i_eyebrow": Region(0.016, 1.689, (0.0, 1.0, 0.0), (0.012, 0.013), "brow", "ENS"),
        "raise_l_m_eyebrow": Region(0.033, 1.695, (0.0, 1.0, 0.0), (0.011, 0.013), "brow", "ENS"),
        "raise_l_o_eyebrow": Region(0.050, 1.690, (0.0, 1.0, 0.0), (0.011, 0.013), "brow", "ENS"),
        "squeeze_l_eyebrow": Region(0.022, 1.689, (-1.0, 0.0, 0.0), (0.014, 0.012), "brow", "ES"),
        "puff_l_cheek": Region(0.042, 1.610, (1.0, 0.0, 0.3), (0.018, 0.018), "any", "ES"),
        "lift_l_cheek": Region(0.036, 1.634, (0.0, 1.0, 0.3), (0.019, 0.015), "cheek", "ENS"),
        "stretch_l_nose": Region(0.012, 1.620, (1.0, 0.0, 0.0), (0.008, 0.008), "any", "ENS"),
    }
    regions = dict(left)
    for name, region in left.items():
        regions[name.replace("_l_", "_r_").replace("_lm", "_rm")] = _mirror(region)
    regions |= {
        "lower_t_midlip": Region(0.0, y0, (0.0, -1.0, 0.0), (0.010, 0.008), "upper", "MNS"),
        "raise_b_midlip": Region(0.0, y0, (0.0, 1.0, 0.0), (0.010, 0.010), "lower", "MNS"),
        "lower_t_midlip_o": Region(0.0, top, (0.0, -1.0, 0.0), (0.012, 0.009), "upper", "MNS"),
        "raise_b_midlip_o": Region(0.0, bottom, (0.0, 1.0, 0.0), (0.012, 0.01), "lower", "MNS"),
        "push_b_lip": Region(0.0, y0 - 0.005, (0.0, 0.0, 1.0), (0.02, 0.008), "lower", "MNS"),
        "push_t_lip": Region(0.0, y0 + 0.005, (0.0, 0.0, 1.0), (0.02, 0.008), "upper", "MNS"),
        "depress_chin": Region(0.0, 1.566, (0.0, 1.0, 0.0), (0.016, 0.012), "lower", "MNS"),
        "thrust_jaw": Region(0.0, 1.57, (0.0, 0.0, 1.0), (1.0, 1.0), "jaw", "MNS"),
        "shift_jaw": Region(0.0, 1.57, (1.0, 0.0, 0.0), (1.0, 1.0), "jaw", "MW"),
        "raise_nose": Region(0.0, 1.625, (0.0, 1.0, 0.0), (0.012, 0.012), "any", "ENS"),
        "bend_nose": Region(0.0, 1.628, (1.0, 0.0, 0.0), (0.010, 0.010), "any", "ENS"),
    }
    for name, region in regions.items():
        if name + "_o" in regions or name.endswith("_o"):
            contour: Contour = "outer" if name.endswith("_o") else "inner"
            regions[name] = Region(
                region.x, region.y, region.direction, region.spread, region.side,
                region.unit, contour,
            )  # fmt: skip
    return regions


CORNER_X: Final[float] = landmarks.MOUTH_HALF_WIDTH + 0.006
"""Where the skin beside a mouth corner bunches up in a smile (m)."""


def _secondaries() -> dict[str, tuple[Secondary, ...]]:
    """What a smile carries along: the raised corners bunch the cheek up and forward beside
    the nasolabial fold, which deepens into a crease from the nose's wing to past the corner;
    the lifted cheek narrows the eye from below."""
    fold = np.arctan2(1.586 - 1.617, 0.035 - 0.017)
    smile = (
        Secondary(0.0262, 1.6015, (0.0, 0.0, -1.0), 0.016, 0.0055, fold, 0.16),
        Secondary(0.037, 1.607, (0.25, 0.5, 1.0), 0.014, 0.011, fold, 0.55),
        # the skin beside and below the corners rises with them, curving the mouth's outline
        Secondary(CORNER_X, landmarks.MOUTH_Y - 0.006, (0.1, 1.0, -0.1), 0.011, 0.011, 0.0, 0.35),
    )
    cheek = (
        Secondary(0.034, 1.645, (0.0, 0.5, 1.0), 0.016, 0.008, 0.0, 0.25),
        # the skin at the eye's outer corner bunches up with the cheek (the crow's feet)
        Secondary(0.054, 1.653, (0.2, 1.0, 0.3), 0.011, 0.008, 0.5, 0.3),
    )
    left = {
        "raise_l_cornerlip": smile,
        "raise_l_cornerlip_o": smile,
        "lift_l_cheek": cheek,
    }
    result = dict(left)
    for name, bumps in left.items():
        result[name.replace("_l_", "_r_")] = tuple(_mirror_secondary(b) for b in bumps)
    return result


SMILE_GAIN: Final[float] = 1.5
"""Raising a lip corner moves it by this many FAPU per unit. The agent is stylised and small on
the screen: at the corpus' values (a polite smile raises the corners by about 110 MNS, 2 mm)
a smile would barely read, so the corners, and the cheek they carry along, move half as much
again; every other FAP moves its feature point by exactly one FAPU per unit."""

REGIONS: Final[dict[str, Region]] = _regions()
"""FAP channel name → its region, for every FAP that deforms the skin."""

BASIS_FAPS: Final[tuple[str, ...]] = tuple(sorted(REGIONS))
"""Rows of the displacement basis, in this order."""

SECONDARIES: Final[dict[str, tuple[Secondary, ...]]] = _secondaries()
"""FAP channel name → the skin it carries along (for the FAPs of a smile)."""


def _side_mask(side: Side, positions: np.ndarray, tags: dict[str, np.ndarray]) -> np.ndarray:
    y = positions[:, 1]
    if side == "upper":
        return 1.0 - tags["lower"]
    if side == "lower":
        return tags["lower"]
    if side == "jaw":
        return tags["jaw"]
    if side == "brow":
        return smoothstep(landmarks.EYE_Y + 0.007, landmarks.EYE_Y + 0.019, y)
    if side == "cheek":
        return smoothstep(landmarks.EYE_Y - 0.004, landmarks.EYE_Y - 0.016, y) * (
            1.0 - 0.6 * tags["lower"]
        )
    return np.ones(len(positions))


def region_weights(
    region: Region, positions: np.ndarray, tags: dict[str, np.ndarray]
) -> np.ndarray:
    """Influence [shape=(N,)] in [0, 1] of ``region`` on rest ``positions`` [shape=(N, 3)]."""
    x, y, z = positions.T
    sx, sy = region.spread
    falloff = np.exp(-(((x - region.x) / sx) ** 2) - ((y - region.y) / sy) ** 2)
    # only the front of the face, not the back of the head behind the same (x, y)
    falloff *= smoothstep(0.02, 0.05, z)
    if region.contour == "inner":
        falloff *= 1.0 - tags["outer"]
    elif region.contour == "outer":
        falloff *= tags["outer"]
    return falloff * _side_mask(region.side, positions, tags)


def secondary_weights(bump: Secondary, positions: np.ndarray) -> np.ndarray:
    """Influence [shape=(N,)] of a secondary bump on rest ``positions`` [shape=(N, 3)]."""
    x, y, z = positions.T
    c, s = np.cos(bump.angle), np.sin(bump.angle)
    along = (x - bump.x) * c + (y - bump.y) * s
    across = -(x - bump.x) * s + (y - bump.y) * c
    falloff = np.exp(-((along / bump.along) ** 2) - (across / bump.across) ** 2)
    return falloff * smoothstep(0.02, 0.05, z)


def displacement_basis(positions: np.ndarray, tags: dict[str, np.ndarray]) -> np.ndarray:
    """Displacement per FAP unit of each vertex.

    Parameters
    ----------
    positions : np.ndarray [shape=(N, 3)]
        Rest positions of the deformable vertices.
    tags : dict of str → np.ndarray [shape=(N,)]
        ``"lower"`` (lower-lip side, 0..1), ``"outer"`` (0 on the lips' inner contour, 1 from
        the vermilion border out) and ``"jaw"`` (jaw weight) of each vertex.

    Returns
    -------
    np.ndarray [shape=(len(BASIS_FAPS), N, 3)]
        Metres of displacement for a FAP value of 1.
    """
    basis = np.zeros((len(BASIS_FAPS), len(positions), 3))
    for k, name in enumerate(BASIS_FAPS):
        region = REGIONS[name]
        direction = np.asarray(region.direction, dtype=float)
        direction /= np.linalg.norm(direction)
        weights = region_weights(region, positions, tags)
        basis[k] = weights[:, None] * direction * landmarks.FAPU_METRES[region.unit]
        if "cornerlip" in name and name.startswith("raise"):
            basis[k] *= SMILE_GAIN
        for bump in SECONDARIES.get(name, ()):
            carried = np.asarray(bump.direction, dtype=float)
            carried /= np.linalg.norm(carried)
            amount = bump.gain * secondary_weights(bump, positions)
            amount *= SMILE_GAIN if "cornerlip" in name else 1.0
            basis[k] += amount[:, None] * carried * landmarks.FAPU_METRES[region.unit]
    return basis


def normal_basis(
    positions: np.ndarray,
    triangles: np.ndarray,
    normals: np.ndarray,
    basis: np.ndarray,
    deformable: np.ndarray,
    *,
    probe: float = 0.005,
) -> np.ndarray:
    """Change of each deformable vertex normal per FAP unit, linearised around the rest shape.

    Parameters
    ----------
    positions, normals : np.ndarray [shape=(N, 3)]
        The whole mesh at rest.
    triangles : np.ndarray [shape=(M, 3)]
    basis : np.ndarray [shape=(K, F, 3)]
        Displacements of the ``F`` deformable vertices.
    deformable : np.ndarray [shape=(F,)]
        Their indices into ``positions``.
    probe : float
        Largest displacement (m) of the finite-difference step: about what a smile or a
        pout moves, so the linearised normals stay right at the values FAPs reach.

    Returns
    -------
    np.ndarray [shape=(K, F, 3)]
    """
    result = np.zeros_like(basis)
    for k in range(len(basis)):
        largest = np.abs(basis[k]).max()
        if largest == 0:
            continue
        step = probe / largest
        moved = positions.copy()
        moved[deformable] += step * basis[k]
        result[k] = (vertex_normals(moved, triangles)[deformable] - normals[deformable]) / step
    return result
