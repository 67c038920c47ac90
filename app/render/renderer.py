"""The moderngl renderer of the agent: one vertex buffer, one draw call, deformation on the GPU.

The rest mesh, skinning weights and FAP displacement basis are uploaded once. Each frame uploads
only the joint matrices (24 × 16 floats) and the values of the FAPs that are non-zero.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import moderngl
import numpy as np

from app.agent import landmarks
from app.agent.model import AgentModel
from app.agent.pose import Pose
from app.agent.skeleton import MAX_JOINTS
from app.render.camera import Camera
from synthesis.resources import ASSETS

MAX_ACTIVE = 64
"""Most FAPs the shader applies in one frame (its uniform arrays' size)."""

BASIS_WIDTH = 2048
"""Texels per basis-texture row: vertex ``f`` sits at column ``f % 2048``."""


def _uniform(program: moderngl.Program, name: str) -> moderngl.Uniform:
    return cast(moderngl.Uniform, program[name])


def load_program(ctx: moderngl.Context, name: str) -> moderngl.Program:
    """Compile ``assets/shaders/<name>.glsl``, whose stages are split by ``#if defined``."""
    source = (ASSETS / "shaders" / f"{name}.glsl").read_text(encoding="utf-8")
    version, _, body = source.partition("\n")

    def stage(define: str) -> str:
        return f"{version}\n#define {define}\n{body}"

    return ctx.program(
        vertex_shader=stage("VERTEX_SHADER"), fragment_shader=stage("FRAGMENT_SHADER")
    )


@dataclass(frozen=True, slots=True)
class Lighting:
    """Soft three-point lighting (linear RGB intensities, directions towards the lights)."""

    key_direction: tuple[float, float, float] = (0.55, 0.55, 0.75)
    key_color: tuple[float, float, float] = (1.05, 0.98, 0.9)
    fill_direction: tuple[float, float, float] = (-0.8, 0.1, 0.6)
    fill_color: tuple[float, float, float] = (0.28, 0.31, 0.36)
    rim_direction: tuple[float, float, float] = (-0.3, 0.5, -0.8)
    rim_color: tuple[float, float, float] = (0.7, 0.72, 0.8)
    sky_color: tuple[float, float, float] = (0.30, 0.31, 0.34)
    ground_color: tuple[float, float, float] = (0.14, 0.12, 0.11)


class Renderer:
    """Draws an :class:`AgentModel` in a given :class:`Pose` into the bound framebuffer.

    Parameters
    ----------
    ctx : moderngl.Context
    model : AgentModel
    lighting : Lighting
    """

    def __init__(
        self, ctx: moderngl.Context, model: AgentModel, *, lighting: Lighting | None = None
    ) -> None:
        self.ctx = ctx
        self.model = model
        self.program = load_program(ctx, "agent")
        self.background = load_program(ctx, "background")
        self._vao = self._upload_mesh()
        self._basis = self._upload_basis()
        self._empty_vao = ctx.vertex_array(self.background, [])
        self._set_constants(lighting or Lighting())

    def _upload_mesh(self) -> moderngl.VertexArray:
        mesh = self.model.mesh
        face = np.full(mesh.n_vertices, -1, dtype=np.int32)
        face[self.model.face_vertices] = np.arange(len(self.model.face_vertices))
        floats = np.hstack(
            [
                mesh.positions,
                mesh.normals,
                mesh.colors,
                mesh.aux,
                mesh.weights,
                mesh.materials[:, None],
                mesh.occlusion[:, None],
            ]
        ).astype("f4")
        ints = np.hstack([mesh.joints, face[:, None]]).astype("i4")
        float_buffer = self.ctx.buffer(floats.tobytes())
        int_buffer = self.ctx.buffer(ints.tobytes())
        index_buffer = self.ctx.buffer(mesh.triangles.astype("i4").tobytes())
        return self.ctx.vertex_array(
            self.program,
            [
                (
                    float_buffer,
                    "3f 3f 3f 3f 4f 1f 1f",
                    "in_position",
                    "in_normal",
                    "in_color",
                    "in_aux",
                    "in_weights",
                    "in_material",
                    "in_occlusion",
                ),
                (int_buffer, "4i 1i", "in_joints", "in_face"),
            ],
            index_buffer,
        )

    def _upload_basis(self) -> moderngl.Texture:
        """Position and normal deltas of every FAP as RGB float texels."""
        positions, normals = self.model.basis, self.model.normal_basis
        count, n_face, _ = positions.shape
        rows_per_fap = max(1, -(-n_face // BASIS_WIDTH))
        padded = rows_per_fap * BASIS_WIDTH
        texels = np.zeros((max(count, 1), 2, padded, 3), dtype="f4")
        texels[:count, 0, :n_face] = positions
        texels[:count, 1, :n_face] = normals
        texture = self.ctx.texture(
            (BASIS_WIDTH, max(count, 1) * 2 * rows_per_fap), 3, texels.tobytes(), dtype="f4"
        )
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        _uniform(self.program, "basis_width").value = BASIS_WIDTH
        _uniform(self.program, "basis_rows_per_fap").value = rows_per_fap
        return texture

    def _set_constants(self, lighting: Lighting) -> None:
        for name in (
            "key_direction",
            "fill_direction",
            "rim_direction",
        ):
            direction = np.asarray(getattr(lighting, name), dtype=float)
            _uniform(self.program, name).value = tuple(direction / np.linalg.norm(direction))
        for name in ("key_color", "fill_color", "rim_color", "sky_color", "ground_color"):
            _uniform(self.program, name).value = getattr(lighting, name)
        style = self.model.style
        _uniform(self.program, "iris_color").value = style.iris
        _uniform(self.program, "sclera_color").value = style.sclera
        _uniform(self.program, "lip_color").value = style.lips
        _uniform(self.program, "mouth_y").value = landmarks.MOUTH_Y
        _uniform(self.program, "mouth_half_width").value = landmarks.MOUTH_HALF_WIDTH
        _uniform(self.background, "top_color").value = style.background_top
        _uniform(self.background, "bottom_color").value = style.background_bottom

    def draw(self, pose: Pose, camera: Camera, *, aspect: float) -> None:
        """Draw the background and the agent in ``pose`` into the bound framebuffer."""
        ctx = self.ctx
        ctx.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self._empty_vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.enable(moderngl.DEPTH_TEST)
        program = self.program
        _uniform(program, "view_projection").write(
            camera.view_projection(aspect).T.astype("f4").tobytes()
        )
        _uniform(program, "camera_position").value = camera.eye
        matrices = np.zeros((MAX_JOINTS, 4, 4), dtype="f4")
        matrices[: len(pose.matrices)] = pose.matrices
        _uniform(program, "joint_matrices").write(
            np.ascontiguousarray(matrices.transpose(0, 2, 1)).tobytes()
        )
        rows = np.flatnonzero(pose.fap_values)[:MAX_ACTIVE]
        active_rows = np.zeros(MAX_ACTIVE, dtype="i4")
        active_values = np.zeros(MAX_ACTIVE, dtype="f4")
        active_rows[: len(rows)] = rows
        active_values[: len(rows)] = pose.fap_values[rows]
        _uniform(program, "active_count").value = len(rows)
        _uniform(program, "active_rows").write(active_rows.tobytes())
        _uniform(program, "active_values").write(active_values.tobytes())
        self._basis.use(0)
        _uniform(program, "basis").value = 0
        self._vao.render(moderngl.TRIANGLES)

    def release(self) -> None:
        for resource in (self._vao, self._empty_vao, self._basis, self.program, self.background):
            resource.release()
