"""The moderngl renderer of the agent: FAP deformation on the CPU, skinning and light on the GPU.

The mesh's static attributes (colours, skinning weights, shading parameters) are uploaded once.
Each frame writes the joint matrices (24 × 16 floats) and, when the FAP values changed, the
positions and normals of the face; a prepared backdrop (background and cleared depth) is copied
into the framebuffer (only the given clip of it, for a target that kept its last frame), and the
batches of :mod:`app.render.batches` are drawn by the variants of ``agent.glsl``: one per pass
(skin, eye, plain) and sidedness.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import moderngl
import numpy as np

from app.agent import eyes
from app.agent.model import AgentModel
from app.agent.pose import Pose
from app.agent.skeleton import EYE_RADIUS, MAX_JOINTS
from app.render import batches
from app.render.camera import Camera
from app.render.damage import AgentBounds, PixelRect
from app.render.deform import FaceDeformation
from synthesis.resources import ASSETS

BACKGROUND_ROWS = 24
"""Bands of the background gradient."""

CROW_FEET: tuple[float, float] = (50.0, 190.0)
"""Cheek raise (``lift_{l,r}_cheek``, FAPU) where the crow's feet begin to show and where
they are deepest: a polite smile shows none, a laugh's apex all."""


def _uniform(program: moderngl.Program, name: str) -> moderngl.Uniform:
    return cast(moderngl.Uniform, program[name])


def _set(program: moderngl.Program, name: str, value: object) -> None:
    """Set a uniform if the pass uses it (the compiler drops unused ones)."""
    if name in program:
        _uniform(program, name).value = value


def load_program(
    ctx: moderngl.Context, name: str, defines: tuple[str, ...] = ()
) -> moderngl.Program:
    """Compile ``assets/shaders/<name>.glsl``, whose stages are split by ``#if defined``."""
    source = (ASSETS / "shaders" / f"{name}.glsl").read_text(encoding="utf-8")
    version, _, body = source.partition("\n")
    extra = "".join(f"#define {define}\n" for define in defines)

    def stage(define: str) -> str:
        return f"{version}\n#define {define}\n{extra}{body}"

    return ctx.program(
        vertex_shader=stage("VERTEX_SHADER"), fragment_shader=stage("FRAGMENT_SHADER")
    )


def _defines(pass_: batches.Pass, cull: bool, joints: int) -> tuple[str, ...]:
    """The ``agent.glsl`` variant of a batch: its pass, whether it is seen from both sides,
    and four joints a vertex where some vertex has four."""
    sides = () if cull else ("TWO_SIDED",)
    return (f"{pass_.upper()}_PASS", *sides, *(("FOUR_JOINTS",) if joints > 3 else ()))


def _copy_box(target: moderngl.Framebuffer, source: moderngl.Framebuffer, box: PixelRect) -> None:
    """Copy colour and depth of ``box`` from ``source`` into ``target`` (moderngl copies only
    whole framebuffers)."""
    from OpenGL import GL

    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, source.glo)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, target.glo)
    GL.glBlitFramebuffer(
        box.x0, box.y0, box.x1, box.y1, box.x0, box.y0, box.x1, box.y1,
        GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT, GL.GL_NEAREST,
    )  # fmt: skip


def outer_eye_corner() -> tuple[float, float]:
    """Rest (x, y) of the left eye's outer corner (m); the right one mirrors it."""
    centre = eyes.eye_centre("l")
    return (float(centre[0] + EYE_RADIUS * np.sin(eyes.CORNER)), float(centre[1]))


@dataclass(frozen=True, slots=True)
class Lighting:
    """Soft three-point lighting (linear RGB intensities, directions towards the lights)."""

    key_direction: tuple[float, float, float] = (0.55, 0.55, 0.75)
    key_color: tuple[float, float, float] = (1.05, 0.98, 0.9)
    fill_direction: tuple[float, float, float] = (-0.8, 0.1, 0.6)
    # a warm fill: the shadow side of the face stays skin-coloured rather than grey
    fill_color: tuple[float, float, float] = (0.36, 0.33, 0.32)
    rim_direction: tuple[float, float, float] = (-0.3, 0.5, -0.8)
    rim_color: tuple[float, float, float] = (0.7, 0.72, 0.8)
    sky_color: tuple[float, float, float] = (0.31, 0.30, 0.31)
    ground_color: tuple[float, float, float] = (0.16, 0.13, 0.12)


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
        mesh = model.mesh
        inner = np.zeros(mesh.n_vertices, dtype=bool)
        head = mesh.part("head")
        inner[head] = mesh.aux[head, 0] > 0
        self.draw_batches = batches.draw_batches(mesh, inner)
        self._joints, self._weights, slots = batches.skinning(mesh)
        self.programs = {
            (batch.pass_, batch.cull): load_program(
                ctx, "agent", _defines(batch.pass_, batch.cull, slots)
            )
            for batch in self.draw_batches.batches
        }
        self.background = load_program(ctx, "background")
        self._deformation = FaceDeformation(model, self.draw_batches.order)
        self._deformed = False  # vertex rows changed since the last upload
        self._view: tuple[object, np.ndarray, bytes] = (None, np.eye(4), b"")
        self.bounds = AgentBounds(
            mesh.positions, mesh.joints, mesh.weights, self._deformation.vertices, MAX_JOINTS
        )
        self._vertices = np.hstack([mesh.positions, mesh.normals]).astype("f4")[
            self.draw_batches.order
        ]
        self._matrices = np.zeros((MAX_JOINTS, 4, 4), dtype="f4")
        self._dynamic = ctx.buffer(self._vertices.tobytes(), dynamic=True)
        self._static, self._indices = self._upload_static()
        self._vaos = {name: self._vertex_array(program) for name, program in self.programs.items()}
        self._empty_vao = ctx.vertex_array(self.background, [])
        self._backdrops: dict[tuple[int, int, bool], moderngl.Framebuffer] = {}
        names = model.fap_names
        self._cheeks = [names.index(f"lift_{side}_cheek") for side in "lr"]
        self._set_constants(lighting or Lighting())

    def _upload_static(self) -> tuple[moderngl.Buffer, moderngl.Buffer]:
        mesh = self.model.mesh
        floats = np.hstack(
            [
                mesh.colors,
                batches.aux(mesh),
                self._joints.astype(float),
                self._weights,
                batches.shading(mesh),
                mesh.occlusion[:, None],
            ]
        ).astype("f4")[self.draw_batches.order]
        return self.ctx.buffer(floats.tobytes()), self.ctx.buffer(
            self.draw_batches.indices.tobytes()
        )

    def _vertex_array(self, program: moderngl.Program) -> moderngl.VertexArray:
        return self.ctx.vertex_array(
            program,
            [
                (self._dynamic, "3f 3f", "in_position", "in_normal"),
                (
                    self._static,
                    "3f 3f 4f 4f 4f 1f",
                    "in_color",
                    "in_aux",
                    "in_joints",
                    "in_weights",
                    "in_shading",
                    "in_occlusion",
                ),
            ],
            self._indices,
            skip_errors=True,
        )

    def _set_constants(self, lighting: Lighting) -> None:
        style = self.model.style
        constants: dict[str, object] = {
            "iris_color": style.iris,
            "sclera_color": style.sclera,
            "lip_color": style.lips,
            "lip_specular": batches.LIP_SPECULAR,
            "canthus": outer_eye_corner(),
        }
        for name in ("key_direction", "fill_direction", "rim_direction"):
            direction = np.asarray(getattr(lighting, name), dtype=float)
            constants[name] = tuple(direction / np.linalg.norm(direction))
        for name in ("key_color", "fill_color", "rim_color", "sky_color", "ground_color"):
            constants[name] = getattr(lighting, name)
        for program in self.programs.values():
            for name, value in constants.items():
                _set(program, name, value)
        _uniform(self.background, "top_color").value = style.background_top
        _uniform(self.background, "bottom_color").value = style.background_bottom
        _uniform(self.background, "rows").value = BACKGROUND_ROWS

    def _view_projection(self, camera: Camera, aspect: float, flip_y: bool) -> np.ndarray:
        """The camera's matrix, kept while the camera stays (numpy's small-matrix calls cost
        a quarter millisecond a frame)."""
        key = (camera, aspect, flip_y)
        if self._view[0] != key:
            view_projection = camera.view_projection(aspect)
            if flip_y:
                view_projection = np.diag([1.0, -1.0, 1.0, 1.0]) @ view_projection
            self._view = (key, view_projection, view_projection.T.astype("f4").tobytes())
        return self._view[1]

    def _deform(self, pose: Pose) -> None:
        self._deformed |= self._deformation.apply(pose.fap_values, self._vertices)

    def screen_rect(
        self, pose: Pose, camera: Camera, *, aspect: float, flip_y: bool = False
    ) -> PixelRect:
        """The pixels of the current viewport the agent in ``pose`` can cover."""
        self._deform(pose)
        return self.bounds.rect(
            pose.matrices,
            self._view_projection(camera, aspect, flip_y),
            self.ctx.viewport,
            self._deformation.bounds,
        )

    def _upload_pose(self, pose: Pose, camera: Camera, aspect: float, flip_y: bool) -> None:
        self._deform(pose)
        if self._deformed:
            self._dynamic.write(self._vertices)
            self._deformed = False
        self._matrices[: len(pose.matrices)] = pose.matrices
        joints = self._matrices.transpose(0, 2, 1).tobytes()
        self._view_projection(camera, aspect, flip_y)
        view_projection_bytes = self._view[2]
        low, high = CROW_FEET
        crinkle = tuple(
            float(np.clip((pose.fap_values[k] - low) / (high - low), 0.0, 1.0))
            for k in self._cheeks
        )
        for program in self.programs.values():
            _uniform(program, "view_projection").write(view_projection_bytes)
            _uniform(program, "joint_matrices").write(joints)
            _set(program, "camera_position", camera.eye)
        for (pass_, _), program in self.programs.items():
            if pass_ == "skin":
                _set(program, "crinkle", crinkle)

    def draw(
        self,
        pose: Pose,
        camera: Camera,
        *,
        aspect: float,
        flip_y: bool = False,
        clip: PixelRect | None = None,
    ) -> None:
        """Draw the background and the agent in ``pose`` into the bound framebuffer.

        Parameters
        ----------
        pose : Pose
        camera : Camera
        aspect : float
            Width / height of the viewport.
        flip_y : bool
            Draw upside down, so that reading the framebuffer back gives the top row first.
        clip : PixelRect, optional
            Change only these pixels (the rest keeps what the target holds): a target that
            kept the last frame passes the union of its and this frame's :meth:`screen_rect`.
        """
        ctx = self.ctx
        self._upload_pose(pose, camera, aspect, flip_y)
        drawn_after = self._restore(flip_y, clip)
        if clip is not None:
            ctx.scissor = clip.scissor
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.front_face = "cw" if flip_y else "ccw"
        for batch in self.draw_batches.batches:
            if batch.cull:
                ctx.enable(moderngl.CULL_FACE)
            else:
                ctx.disable(moderngl.CULL_FACE)
            self._vaos[batch.pass_, batch.cull].render(
                moderngl.TRIANGLES, vertices=batch.count, first=batch.first
            )
        ctx.disable(moderngl.CULL_FACE)
        ctx.front_face = "ccw"
        if drawn_after:
            # after the agent, so the depth test skips every pixel it covers
            self._draw_background(flip_y)
        if clip is not None:
            ctx.scissor = None

    def _restore(self, flip_y: bool, clip: PixelRect | None) -> bool:
        """Put the background and a cleared depth buffer under ``clip`` (default: all).

        Returns whether the background is still to be drawn, after the agent. A copy of a
        prepared backdrop costs llvmpipe far less than a pass over every pixel, but a
        multisampled target cannot receive one, and into a window's framebuffer a copy is
        slower than drawing (measured under Xvfb). There a whole frame is cleared and the
        background drawn after the agent; a part of one is restored by the background drawn
        first, writing its depth (llvmpipe clears a part of a framebuffer as slowly as it
        draws it, but the whole as a fill of memory).
        """
        ctx = self.ctx
        if self._copy_backdrop(flip_y, clip):
            return False
        if clip is None:
            ctx.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
            return True
        ctx.scissor = clip.scissor
        ctx.depth_func = "1"  # always
        self._draw_background(flip_y)
        ctx.depth_func = "<"
        return False

    def _copy_backdrop(self, flip_y: bool, clip: PixelRect | None) -> bool:
        """Copy the prepared background and a cleared depth buffer into the bound framebuffer
        (only ``clip``'s pixels: llvmpipe copies a box as memory, but a scissored copy by
        drawing it); False where the target cannot receive a copy."""
        target = self.ctx.fbo
        if target is None or target is self.ctx.screen:
            return False
        if target.samples or target.depth_attachment is None:
            return False
        key = (*target.size, flip_y)
        backdrop = self._backdrops.get(key)
        viewport = self.ctx.viewport
        if backdrop is None:
            if len(self._backdrops) >= 4:  # targets of ever new sizes: keep a few
                self._release_backdrops()
            backdrop = self._render_backdrop(target.size, flip_y)
            self._backdrops[key] = backdrop
        if clip is None:
            self.ctx.copy_framebuffer(target, backdrop)
        elif not clip.empty:
            _copy_box(target, backdrop, clip)
        target.use()
        self.ctx.viewport = viewport
        return True

    def _render_backdrop(self, size: tuple[int, int], flip_y: bool) -> moderngl.Framebuffer:
        ctx = self.ctx
        color = ctx.renderbuffer(size, 4)
        depth = ctx.depth_renderbuffer(size)
        backdrop = ctx.framebuffer([color], depth)
        backdrop.use()
        ctx.viewport = (0, 0, *size)
        ctx.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        self._draw_background(flip_y)
        return backdrop

    def _draw_background(self, flip_y: bool) -> None:
        """The background gradient where the depth buffer is still clear."""
        self.ctx.enable(moderngl.DEPTH_TEST)
        _uniform(self.background, "flip").value = -1.0 if flip_y else 1.0
        self._empty_vao.render(moderngl.TRIANGLE_STRIP, vertices=2 * (BACKGROUND_ROWS + 1))

    def _release_backdrops(self) -> None:
        for backdrop in self._backdrops.values():
            for attachment in (*backdrop.color_attachments, backdrop.depth_attachment):
                if attachment is not None:
                    attachment.release()
            backdrop.release()
        self._backdrops.clear()

    def release(self) -> None:
        resources: list[moderngl.VertexArray | moderngl.Buffer | moderngl.Program] = [
            *self._vaos.values(),
            self._empty_vao,
            self._dynamic,
            self._static,
            self._indices,
            *self.programs.values(),
            self.background,
        ]
        for resource in resources:
            resource.release()
        self._release_backdrops()
