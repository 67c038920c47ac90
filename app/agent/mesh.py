"""Triangle meshes of the agent's parts and the helpers that build them from parametric grids.

Every part is a :class:`Part`: vertex positions, normals, colours, a material, the joints that
move each vertex (up to four, linear-blend skinning) and a flag for vertices that FAPs deform.
Parts are merged into one :class:`Mesh` that the renderer draws in a single call.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

GridFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""(u, v) [shape=(R, C)] each → positions [shape=(R, C, 3)]."""


class Material(IntEnum):
    """Shading model of a vertex; the fragment shader branches on it."""

    SKIN = 0
    CLOTH = 1
    EYE = 2
    HAIR = 3
    MOUTH = 4
    TEETH = 5
    LIP = 6
    BROW = 7


@dataclass(slots=True)
class Part:
    """A piece of the agent before merging.

    Parameters
    ----------
    positions : np.ndarray [shape=(N, 3)]
        Rest positions in metres (y up, the agent faces +z, its left is +x).
    triangles : np.ndarray [shape=(M, 3)]
        Vertex indices, counter-clockwise seen from outside.
    colors : np.ndarray [shape=(N, 3)]
        Linear RGB albedo.
    material : Material
    joints : np.ndarray [shape=(N, 4)]
        Indices into :data:`app.agent.skeleton.JOINTS`.
    weights : np.ndarray [shape=(N, 4)]
        Skinning weights, rows summing to 1.
    deformable : bool
        Whether FAP displacements apply to this part's vertices.
    aux : np.ndarray [shape=(N, 3)]
        Material-specific data: the direction from the eye centre for eyes, zeros elsewhere.
    occlusion : np.ndarray [shape=(N,)]
        Baked ambient occlusion in [0, 1] (1 = open).
    """

    positions: np.ndarray
    triangles: np.ndarray
    colors: np.ndarray
    material: Material
    joints: np.ndarray
    weights: np.ndarray
    deformable: bool = False
    aux: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    occlusion: np.ndarray = field(default_factory=lambda: np.zeros(0))
    normals: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def __post_init__(self) -> None:
        n = len(self.positions)
        if len(self.aux) != n:
            self.aux = np.zeros((n, 3))
        if len(self.occlusion) != n:
            self.occlusion = np.ones(n)
        if len(self.normals) != n:
            self.normals = vertex_normals(self.positions, self.triangles)


@dataclass(frozen=True, slots=True)
class Mesh:
    """All parts merged: arrays indexed by vertex, plus where each part's vertices start.

    Parameters
    ----------
    positions, normals, colors, aux : np.ndarray [shape=(N, 3)]
    materials : np.ndarray [shape=(N,)]
    joints : np.ndarray [shape=(N, 4)] of int
    weights : np.ndarray [shape=(N, 4)]
    occlusion : np.ndarray [shape=(N,)]
    deformable : np.ndarray [shape=(N,)] of bool
    triangles : np.ndarray [shape=(M, 3)]
    parts : dict of str → (start, stop)
        Vertex ranges of the named parts.
    """

    positions: np.ndarray
    normals: np.ndarray
    colors: np.ndarray
    aux: np.ndarray
    materials: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    occlusion: np.ndarray
    deformable: np.ndarray
    triangles: np.ndarray
    parts: dict[str, tuple[int, int]]

    @property
    def n_vertices(self) -> int:
        return len(self.positions)

    @property
    def n_triangles(self) -> int:
        return len(self.triangles)

    def part(self, name: str) -> slice:
        """Slice of the vertex arrays that holds part ``name``."""
        start, stop = self.parts[name]
        return slice(start, stop)


def merge(parts: Sequence[tuple[str, Part]]) -> Mesh:
    """Concatenate named parts into one mesh, offsetting triangle indices."""
    ranges: dict[str, tuple[int, int]] = {}
    triangles = []
    start = 0
    for name, part in parts:
        triangles.append(part.triangles + start)
        ranges[name] = (start, start + len(part.positions))
        start += len(part.positions)

    def stack(attribute: str) -> np.ndarray:
        return np.concatenate([getattr(p, attribute) for _, p in parts])

    return Mesh(
        positions=stack("positions"),
        normals=stack("normals"),
        colors=stack("colors"),
        aux=stack("aux"),
        materials=np.concatenate([np.full(len(p.positions), int(p.material)) for _, p in parts]),
        joints=stack("joints").astype(np.int32),
        weights=stack("weights"),
        occlusion=stack("occlusion"),
        deformable=np.concatenate([np.full(len(p.positions), p.deformable) for _, p in parts]),
        triangles=np.concatenate(triangles).astype(np.int32),
        parts=ranges,
    )


def grid_triangles(rows: int, cols: int, *, wrap: bool = False) -> np.ndarray:
    """Triangles of a ``rows × cols`` vertex grid (row-major); ``wrap`` closes the columns.

    Returns
    -------
    np.ndarray [shape=(2 * (rows - 1) * (cols - 1 + wrap), 3)]
    """
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols if wrap else cols - 1), indexing="ij")
    a = r * cols + c
    b = r * cols + (c + 1) % cols
    below_a, below_b = a + cols, b + cols
    first = np.stack([a, below_a, b], axis=-1).reshape(-1, 3)
    second = np.stack([b, below_a, below_b], axis=-1).reshape(-1, 3)
    return np.concatenate([first, second])


def grid_part(
    surface: GridFunction,
    u: np.ndarray,
    v: np.ndarray,
    *,
    color: Sequence[float] | np.ndarray,
    material: Material,
    joint: int,
    wrap: bool = False,
    flip: bool = False,
) -> Part:
    """A part from a parametric surface sampled on the ``u`` × ``v`` grid, skinned to ``joint``.

    Parameters
    ----------
    surface : callable
        ``surface(uu, vv)`` with ``uu, vv`` [shape=(len(v), len(u))] → positions [shape=(R, C, 3)].
    u, v : np.ndarray [shape=(C,)], [shape=(R,)]
        Column and row parameters; rows run top to bottom so the default winding faces outward
        for a surface whose u runs counter-clockwise seen from outside.
    """
    uu, vv = np.meshgrid(u, v)
    positions = surface(uu, vv).reshape(-1, 3)
    triangles = grid_triangles(len(v), len(u), wrap=wrap)
    if flip:
        triangles = triangles[:, ::-1]
    n = len(positions)
    colors = np.broadcast_to(np.asarray(color, dtype=float), (n, 3)).copy()
    joints = np.zeros((n, 4), dtype=np.int32)
    joints[:, 0] = joint
    weights = np.zeros((n, 4))
    weights[:, 0] = 1.0
    return Part(positions, triangles, colors, material, joints, weights)


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals [shape=(N, 3)] (unit length; zero for unused vertices)."""
    a, b, c = (positions[triangles[:, i]] for i in range(3))
    face = np.cross(b - a, c - a)
    normals = np.zeros_like(positions, dtype=float)
    for i in range(3):
        np.add.at(normals, triangles[:, i], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)


def smoothstep(edge0: float | np.ndarray, edge1: float | np.ndarray, x: np.ndarray) -> np.ndarray:
    """Hermite step from 0 at ``edge0`` to 1 at ``edge1`` (either order), elementwise (edges
    may be arrays broadcasting with ``x``)."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def ellipsoid(center: Sequence[float], radii: Sequence[float]) -> GridFunction:
    """Surface of an ellipsoid: u = longitude (0 at +z, towards +x), v = latitude (+π/2 top)."""
    cx, cy, cz = center
    rx, ry, rz = radii

    def surface(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return np.stack(
            [cx + rx * np.cos(v) * np.sin(u), cy + ry * np.sin(v), cz + rz * np.cos(v) * np.cos(u)],
            axis=-1,
        )

    return surface
