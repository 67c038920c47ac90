"""FAP deformation of the face on the CPU, into the vertex data the renderer uploads.

Each FAP moves only the skin near its feature point, so only the vertices that some FAP moves
(about half the head) are kept, with their position and normal change per FAP unit in one
table. A frame multiplies the few non-zero FAP values with their rows of that table: on llvmpipe
this costs far less than evaluating the displacement basis in the vertex shader, which runs
that loop for every vertex of every frame.
"""

from __future__ import annotations

import numpy as np

from app.agent.model import AgentModel

MOVED_THRESHOLD = 1e-9
"""Displacement per FAP unit (m) below which a vertex counts as unmoved by that FAP."""


class FaceDeformation:
    """Applies a frame's FAP values to a vertex table of interleaved positions and normals.

    Parameters
    ----------
    model : AgentModel
    order : np.ndarray [shape=(N,)]
        ``order[i]`` is the mesh vertex stored at row ``i`` of the table this writes into.
    """

    def __init__(self, model: AgentModel, order: np.ndarray) -> None:
        basis, normals = model.basis, model.normal_basis
        moved = (np.abs(basis).max(axis=(0, 2)) > MOVED_THRESHOLD) | (
            np.abs(normals).max(axis=(0, 2)) > MOVED_THRESHOLD
        )
        mesh_vertices = model.face_vertices[moved]
        self.vertices = mesh_vertices
        """[shape=(M,)] the mesh vertices FAPs move."""
        row_of = np.empty(len(order), dtype=np.int64)
        row_of[order] = np.arange(len(order))
        self.rows = row_of[mesh_vertices]
        """[shape=(M,)] rows of the vertex table that FAPs move."""
        self.rest = np.hstack(
            [model.mesh.positions[mesh_vertices], model.mesh.normals[mesh_vertices]]
        ).astype(np.float32)
        # [shape=(K, M * 6)]: one row per FAP, the position and normal change of each vertex
        self.table = np.ascontiguousarray(
            np.concatenate([basis[:, moved], normals[:, moved]], axis=2).reshape(len(basis), -1),
            dtype=np.float32,
        )
        self._last: np.ndarray | None = None
        self.bounds = (self.rest[:, :3].min(axis=0), self.rest[:, :3].max(axis=0))
        """(low, high) [shape=(3,)]: the box of the moved vertices' positions after the last
        call (for :class:`~app.render.damage.AgentBounds`)."""

    def apply(self, fap_values: np.ndarray, vertices: np.ndarray) -> bool:
        """Write the deformed rows into ``vertices`` [shape=(N, 6)] float32, in place.

        Returns ``False`` (and writes nothing) when the values equal the last call's.
        """
        if self._last is not None and np.array_equal(fap_values, self._last):
            return False
        self._last = np.array(fap_values, dtype=np.float32)
        active = np.flatnonzero(self._last)
        moved = self.rest
        if len(active):
            delta = self._last[active] @ self.table[active]
            moved = self.rest + delta.reshape(self.rest.shape)
        vertices[self.rows] = moved
        self.bounds = (moved[:, :3].min(axis=0), moved[:, :3].max(axis=0))
        return True
