"""How the agent's mesh is laid out for the GPU: vertex order, draw batches and shading.

Triangles are grouped into batches, each drawn by one pass of ``agent.glsl`` (skin, eye or
plain) with back faces culled or not. Closed surfaces whose triangles face outwards are culled,
which halves their rasterisation; open shells seen from both sides (hair, lids, the inner lips,
the mouth's lining) are not. Batches run front to back (eyes, face, hair, body) so the depth
test rejects hidden pixels before they are shaded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

import numpy as np

from app.agent import landmarks
from app.agent.mesh import Material, Mesh

Pass = Literal["eye", "skin", "plain"]

PASSES: Final[tuple[Pass, ...]] = ("eye", "skin", "plain")

PART_PASS: Final[dict[str, Pass]] = {"head": "skin", "l_eye": "eye", "r_eye": "eye"}
"""Pass of a part (default ``plain``)."""

CULLED_PARTS: Final[frozenset[str]] = frozenset(
    {"head", "neck", "torso", "l_arm", "r_arm", "cavity", "l_pocket", "r_pocket", "tongue"}
    | {"l_eye", "r_eye"}
    | {f"{side}_{lid}_lid" for side in "lr" for lid in ("upper", "lower")}
)
"""Parts that are closed (or seen from outside only) and wound outwards."""

SHADING: Final[dict[Material, tuple[float, float, float, float]]] = {
    Material.SKIN: (0.45, 18.0, 0.05, 0.5),
    Material.LIP: (0.45, 18.0, 0.05, 0.5),
    Material.CLOTH: (0.35, 8.0, 0.015, 0.5),
    Material.EYE: (0.1, 600.0, 0.0, 0.0),
    Material.HAIR: (0.3, 28.0, 0.14, 0.5),
    Material.MOUTH: (0.5, 30.0, 0.05, 0.0),
    Material.TEETH: (0.3, 60.0, 0.12, 0.0),
    Material.BROW: (0.4, 24.0, 0.0, 0.2),
}
"""Per material: wrap of the diffuse light, specular exponent, gloss and rim amount."""

LIP_SPECULAR: Final[tuple[float, float]] = (40.0, 0.14)
"""Specular exponent and gloss of the lips."""


@dataclass(frozen=True, slots=True)
class Batch:
    """A run of the index buffer: ``count`` indices from ``first``, drawn by ``pass_``."""

    pass_: Pass
    cull: bool
    first: int
    count: int


@dataclass(frozen=True, slots=True)
class DrawBatches:
    """The mesh reordered for drawing.

    Parameters
    ----------
    order : np.ndarray [shape=(N,)]
        Mesh vertex at each row of the vertex buffers.
    indices : np.ndarray [shape=(3 * M,)]
        Triangle indices into the rows, batch after batch.
    batches : tuple of Batch
    """

    order: np.ndarray
    indices: np.ndarray
    batches: tuple[Batch, ...]


def lip_borders(aux: np.ndarray) -> np.ndarray:
    """What the skin pass needs for the lips' red at each head vertex [shape=(N, 3)].

    From the head's ``aux`` (flag, rest x, rest y): the height above the mouth line, and the
    upper and lower lip's vermilion border at that x (m; ``agent.glsl`` shows red where the
    height is within the border on its side). The inner lips (flag 1) are all red, the back of
    the head (flag -1) never.
    """
    flag, x, y = aux[:, 0], np.abs(aux[:, 1]), aux[:, 2]
    upper = np.where(x <= landmarks.MOUTH_HALF_WIDTH + 0.001, landmarks.upper_lip_border(x), -0.001)
    lower = np.where(x <= landmarks.MOUTH_HALF_WIDTH, landmarks.lower_lip_border(x), -0.001)
    result = np.stack([y - landmarks.MOUTH_Y, upper, lower], axis=-1)
    # small values: with MSAA a pixel's centre may lie outside its triangle, and a steep
    # extrapolated border would speckle the cheeks with red
    result[flag > 0, 1:] = 0.02
    result[flag < 0, 1:] = -0.002
    return result


def shading(mesh: Mesh) -> np.ndarray:
    """Per-vertex shading parameters [shape=(N, 4)] (see :data:`SHADING`)."""
    table = np.array([SHADING[Material(m)] for m in range(len(Material))])
    return table[mesh.materials]


def aux(mesh: Mesh) -> np.ndarray:
    """The ``in_aux`` attribute [shape=(N, 3)]: lip borders on the head, the model's elsewhere."""
    result = mesh.aux.copy()
    lips = mesh.materials == Material.LIP
    result[lips] = lip_borders(mesh.aux[lips])
    return result


def skinning(mesh: Mesh) -> tuple[np.ndarray, np.ndarray, int]:
    """Each vertex's joints and weights [shape=(N, 4)], its heaviest first, and how many
    slots any vertex fills (the vertex shader fetches no more joints than that)."""
    slots = np.argsort(-mesh.weights, axis=1, kind="stable")
    joints = np.take_along_axis(mesh.joints, slots, axis=1)
    weights = np.take_along_axis(mesh.weights, slots, axis=1)
    return joints, weights, int((weights > 0).sum(axis=1).max())


def _part_of_triangle(mesh: Mesh) -> np.ndarray:
    names = list(mesh.parts)
    starts = np.array([mesh.parts[name][0] for name in names])
    return np.searchsorted(starts, mesh.triangles[:, 0], side="right") - 1


def draw_batches(mesh: Mesh, unculled_vertices: np.ndarray | None = None) -> DrawBatches:
    """Order the mesh into batches.

    Parameters
    ----------
    mesh : Mesh
    unculled_vertices : np.ndarray [shape=(N,)] of bool, optional
        Vertices whose triangles must never be culled even in a culled part (the inner lips).
    """
    names = list(mesh.parts)
    part = _part_of_triangle(mesh)
    passes = np.array([PASSES.index(PART_PASS.get(name, "plain")) for name in names])[part]
    culled = np.array([name in CULLED_PARTS for name in names])[part]
    if unculled_vertices is not None:
        culled &= ~unculled_vertices[mesh.triangles].any(axis=1)
    triangles, batches, first = [], [], 0
    for k, pass_ in enumerate(PASSES):
        for cull in (True, False):
            chosen = np.flatnonzero((passes == k) & (culled == cull))
            if not len(chosen):
                continue
            # Ascending by first vertex: the parts' order (head first, front to back), and
            # within a grid cell by cell, so llvmpipe's vertex cache shades each vertex ~once.
            chosen = chosen[np.argsort(mesh.triangles[chosen].min(axis=1), kind="stable")]
            triangles.append(mesh.triangles[chosen])
            batches.append(Batch(pass_, cull, first, 3 * len(chosen)))
            first += 3 * len(chosen)
    order = np.arange(mesh.n_vertices)
    indices = np.concatenate(triangles).reshape(-1).astype(np.int32)
    return DrawBatches(order, indices, tuple(batches))
