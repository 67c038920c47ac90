"""How the mesh is split into draw batches, and the lips' borders for the skin pass."""

from __future__ import annotations

import numpy as np

from app.agent import landmarks
from app.agent.model import AgentModel
from app.render import batches


def test_every_triangle_is_drawn_once(model: AgentModel) -> None:
    mesh = model.mesh
    drawn_batches = batches.draw_batches(mesh)
    drawn = np.sort(np.sort(drawn_batches.indices.reshape(-1, 3), axis=1), axis=0)
    expected = np.sort(np.sort(mesh.triangles, axis=1), axis=0)
    np.testing.assert_array_equal(drawn, expected)
    ends = [batch.first + batch.count for batch in drawn_batches.batches]
    assert [batch.first for batch in drawn_batches.batches] == [0, *ends[:-1]]
    assert ends[-1] == len(drawn_batches.indices)


def test_inner_lips_are_never_culled(model: AgentModel) -> None:
    mesh = model.mesh
    head = mesh.part("head")
    inner = np.zeros(mesh.n_vertices, dtype=bool)
    inner[head] = mesh.aux[head, 0] > 0
    drawn_batches = batches.draw_batches(mesh, inner)
    for batch in drawn_batches.batches:
        triangles = drawn_batches.indices[batch.first : batch.first + batch.count].reshape(-1, 3)
        if batch.cull:
            assert not inner[triangles].any()


def test_lip_borders_follow_the_vermilion() -> None:
    # (flag, rest x, rest y): on the upper lip, above it, on the lower lip, an inner lip, the
    # back of the head
    aux = np.array(
        [
            [0.0, 0.004, landmarks.MOUTH_Y + 0.004],
            [0.0, 0.004, landmarks.MOUTH_Y + 0.012],
            [0.0, -0.01, landmarks.MOUTH_Y - 0.005],
            [1.0, 0.0, landmarks.MOUTH_Y],
            [-1.0, 0.004, landmarks.MOUTH_Y],
        ]
    )
    borders = batches.lip_borders(aux)
    above, upper, lower = borders.T
    border = np.where(above >= 0, upper, lower)
    inside = border - np.abs(above) > 0
    np.testing.assert_array_equal(inside, [True, False, True, True, False])


def test_culled_parts_are_wound_outwards(model: AgentModel) -> None:
    mesh = model.mesh
    for name in batches.CULLED_PARTS:
        part = mesh.part(name)
        triangles = mesh.triangles[
            (mesh.triangles[:, 0] >= part.start) & (mesh.triangles[:, 0] < part.stop)
        ]
        a, b, c = (mesh.positions[triangles[:, i]] for i in range(3))
        normal = np.cross(b - a, c - a)
        outward = np.einsum("ij,ij->i", normal, (a + b + c) / 3 - mesh.positions[part].mean(axis=0))
        area = np.linalg.norm(normal, axis=1)
        assert area[outward > 0].sum() > 0.98 * area.sum(), name


def test_skinning_puts_the_heaviest_joints_first(
    model: AgentModel, rng: np.random.Generator
) -> None:
    mesh = model.mesh
    joints, weights, slots = batches.skinning(mesh)
    assert slots == 3  # the vertex shader fetches three joints a vertex, not four
    assert (np.diff(weights, axis=1) <= 0).all()
    matrices = rng.normal(size=(int(mesh.joints.max()) + 1, 4, 4))
    before = np.einsum("nk,nkab->nab", mesh.weights, matrices[mesh.joints])
    after = np.einsum("nk,nkab->nab", weights[:, :slots], matrices[joints[:, :slots]])
    np.testing.assert_allclose(after, before, atol=1e-12)
