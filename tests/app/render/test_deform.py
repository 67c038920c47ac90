"""FAP deformation on the CPU, as uploaded by the renderer."""

from __future__ import annotations

import numpy as np

from app.agent.model import AgentModel
from app.render.deform import FaceDeformation


def test_deformation_matches_the_dense_basis(model: AgentModel, rng: np.random.Generator) -> None:
    mesh = model.mesh
    order = np.arange(mesh.n_vertices)
    deformation = FaceDeformation(model, order)
    vertices = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)
    values = np.zeros(len(model.fap_names), dtype=np.float32)
    active = rng.choice(len(values), size=12, replace=False)
    values[active] = rng.normal(0.0, 200.0, size=12)
    assert deformation.apply(values, vertices)
    np.testing.assert_allclose(vertices[:, :3], model.deformed_positions(values), atol=2e-6)
    # unchanged values write nothing; neutral values restore the rest shape
    assert not deformation.apply(values.copy(), vertices)
    assert deformation.apply(np.zeros_like(values), vertices)
    np.testing.assert_allclose(vertices[:, :3], mesh.positions, atol=1e-6)


def test_deformation_writes_rows_of_a_reordered_table(model: AgentModel) -> None:
    mesh = model.mesh
    order = np.arange(mesh.n_vertices)[::-1]
    deformation = FaceDeformation(model, order)
    vertices = np.hstack([mesh.positions, mesh.normals]).astype(np.float32)[order]
    values = np.zeros(len(model.fap_names), dtype=np.float32)
    values[model.fap_names.index("raise_b_midlip")] = 300.0
    deformation.apply(values, vertices)
    np.testing.assert_allclose(vertices[:, :3], model.deformed_positions(values)[order], atol=2e-6)
