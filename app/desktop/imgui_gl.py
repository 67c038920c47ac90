"""ImGui's draw data drawn with moderngl, clipped to the part of the window a frame redraws.

imgui-bundle's glfw backend takes the window's input; its PyOpenGL renderer saves and restores
some twenty pieces of GL state and uploads every list each frame through PyOpenGL. This one
keeps the input side (:class:`GlfwRenderer`) and draws with moderngl into the window's
framebuffer: one program, buffers that grow only when a frame needs more, each command's clip
rectangle cut to the frame's damage (:mod:`app.render.damage`) and skipped where nothing is
left. :meth:`ScreensRenderer.changes` says where a frame's draw data differ from the last one's
(a hover's colour changes only its button's vertices), so the window redraws only there.
"""

from __future__ import annotations

import ctypes
from typing import Any

import moderngl
import numpy as np
from imgui_bundle import imgui
from imgui_bundle.python_backends.glfw_backend import GlfwRenderer

from app.render.damage import PixelRect
from app.render.renderer import load_program


class ScreensRenderer(GlfwRenderer):
    """The glfw input of imgui-bundle with a moderngl renderer.

    Parameters
    ----------
    window : glfw window handle
    ctx : moderngl.Context
        The window's context.
    """

    def __init__(self, window: Any, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self._textures: dict[int, moderngl.Texture] = {}
        self._last: tuple[list[object], list[np.ndarray]] | None = None
        super().__init__(window)

    def _create_device_objects(self) -> None:
        ctx = self.ctx
        self.program = load_program(ctx, "imgui")
        self._vertices = ctx.buffer(reserve=1 << 16, dynamic=True)
        self._indices = ctx.buffer(reserve=1 << 15, dynamic=True)
        self._vao = self._vertex_array()

    def _vertex_array(self) -> moderngl.VertexArray:
        layout = (self._vertices, "2f 2f 4f1", "in_position", "in_uv", "in_color")
        return self.ctx.vertex_array(
            self.program, [layout], self._indices, index_element_size=imgui.INDEX_SIZE
        )

    def _invalidate_device_objects(self) -> None:
        for resource in (self._vao, self._vertices, self._indices, self.program):
            resource.release()

    def _update_texture(self, tex: imgui.ImTextureData) -> None:
        """Create, update or destroy the moderngl texture of one ImGui texture (its id is
        the GL name)."""
        status = imgui.ImTextureStatus
        if tex.status == status.want_create:
            pixels = tex.get_pixels_array()
            texture = self.ctx.texture((tex.width, tex.height), 4, bytes(pixels))
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
            texture.repeat_x = texture.repeat_y = False
            self._textures[texture.glo] = texture
            tex.set_tex_id(texture.glo)
            tex.status = status.ok
        elif tex.status == status.want_updates:
            texture = self._textures[tex.tex_id]
            rows = np.asarray(tex.get_pixels_array()).reshape(tex.height, tex.width, 4)
            for r in tex.updates:
                block = np.ascontiguousarray(rows[r.y : r.y + r.h, r.x : r.x + r.w])
                texture.write(block.tobytes(), viewport=(r.x, r.y, r.w, r.h))
            tex.status = status.ok
        elif tex.status == status.want_destroy:
            found = self._textures.pop(tex.tex_id, None)
            if found is not None:
                found.release()
            tex.set_tex_id(0)
            tex.status = status.destroyed

    def changes(self, draw_data: imgui.ImDrawData) -> PixelRect:
        """The window pixels (GL's bottom-left origin) where ``draw_data`` (after
        ``imgui.render()``) differ from the last call's: empty when nothing changed, the
        triangles whose vertices changed (a hover's colour, a moved marker) when only vertices
        did, the whole window when lists, indices, commands or a texture changed."""
        scale = self.io.display_framebuffer_scale
        width, height = (int(v * k) for v, k in zip(draw_data.display_size, scale, strict=True))
        whole = PixelRect(0, 0, width, height)
        lists = [(c, c.vtx_buffer, c.idx_buffer) for c in draw_data.cmd_lists]
        structure: list[object] = [(width, height)]
        vertices: list[np.ndarray] = []
        indexes: list[bytes] = []
        for commands, vtx, idx in lists:
            raw = ctypes.string_at(vtx.data_address(), vtx.size() * imgui.VERTEX_SIZE)
            vertices.append(np.frombuffer(raw, dtype=np.float32).reshape(-1, 5))
            indexes.append(ctypes.string_at(idx.data_address(), idx.size() * imgui.INDEX_SIZE))
            structure.append(indexes[-1])
            structure.extend(
                (tuple(c.clip_rect), c.tex_ref.get_tex_id(), c.elem_count, c.idx_offset)
                for c in commands.cmd_buffer
            )
        textures = imgui.get_platform_io().textures
        last_structure, last_vertices = self._last or ([], [])
        self._last = (structure, vertices)
        shapes = [v.shape for v in vertices] == [v.shape for v in last_vertices]
        if structure != last_structure or not shapes:
            return whole
        if any(tex.status != imgui.ImTextureStatus.ok for tex in textures):
            return whole
        found = PixelRect(0, 0, 0, 0)
        for index, now, before in zip(indexes, vertices, last_vertices, strict=True):
            found = found.union(_changed_box(index, now, before, height))
        return found.intersect(whole)

    def render(
        self, draw_data: imgui.ImDrawData, clips: tuple[PixelRect, ...] | None = None
    ) -> None:
        """Draw ``draw_data`` into the bound framebuffer, only inside ``clips`` (disjoint
        rectangles of window pixels, GL's bottom-left origin; default: everywhere)."""
        self._update_textures()
        display = self.io.display_size
        scale = self.io.display_framebuffer_scale
        width, height = int(display[0] * scale[0]), int(display[1] * scale[1])
        if width == 0 or height == 0:
            return
        draw_data.scale_clip_rects(scale)
        bounds = clips if clips is not None else (PixelRect(0, 0, width, height),)
        ctx = self.ctx
        ctx.viewport = (0, 0, width, height)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.program["display_size"].value = tuple(display)  # type: ignore[union-attr]
        for commands in draw_data.cmd_lists:
            self._upload(commands)
            for command in commands.cmd_buffer:
                left, top, right, bottom = command.clip_rect
                area = PixelRect(int(left), height - int(bottom), int(right), height - int(top))
                for box in (area.intersect(bound) for bound in bounds):
                    if box.empty or not command.elem_count:
                        continue
                    ctx.scissor = box.scissor
                    self._textures[command.tex_ref.get_tex_id()].use(location=0)
                    self._vao.render(
                        moderngl.TRIANGLES, vertices=command.elem_count, first=command.idx_offset
                    )
        ctx.scissor = None
        ctx.disable(moderngl.BLEND)

    def _upload(self, commands: imgui.ImDrawList) -> None:
        """One list's vertices and indices into the buffers (grown, never shrunk)."""
        vertices = commands.vtx_buffer.size() * imgui.VERTEX_SIZE
        indices = commands.idx_buffer.size() * imgui.INDEX_SIZE
        grown = False
        for buffer, size in ((self._vertices, vertices), (self._indices, indices)):
            if buffer.size < size:
                buffer.orphan(max(size, 2 * buffer.size))
                grown = True
        if grown:  # a vertex array keeps the sizes it was made with
            self._vao.release()
            self._vao = self._vertex_array()
        self._vertices.write(ctypes.string_at(commands.vtx_buffer.data_address(), vertices))
        self._indices.write(ctypes.string_at(commands.idx_buffer.data_address(), indices))


def _changed_box(index: bytes, now: np.ndarray, before: np.ndarray, height: int) -> PixelRect:
    """The box (GL pixels) of one list's triangles that use a changed vertex, before and now.

    ``now`` and ``before`` [shape=(V, 5)]: ImGui's vertices (x, y, u, v and the colour's bits),
    compared bit for bit; ``index`` the list's index buffer."""
    changed = (now.view(np.uint32) != before.view(np.uint32)).any(axis=1)
    if not changed.any():
        return PixelRect(0, 0, 0, 0)
    kind = np.uint16 if imgui.INDEX_SIZE == 2 else np.uint32
    triangles = np.frombuffer(index, dtype=kind).reshape(-1, 3)
    used = np.unique(triangles[changed[triangles].any(axis=1)])
    points = np.concatenate([now[used, :2], before[used, :2]])
    left, top = np.floor(points.min(axis=0)).astype(int) - 1
    right, bottom = np.ceil(points.max(axis=0)).astype(int) + 1
    return PixelRect(int(left), int(height - bottom), int(right), int(height - top))
