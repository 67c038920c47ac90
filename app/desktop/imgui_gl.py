"""ImGui's draw data drawn with moderngl, clipped to the part of the window a frame redraws.

imgui-bundle's glfw backend takes the window's input; its PyOpenGL renderer saves and restores
some twenty pieces of GL state and uploads every list each frame through PyOpenGL. This one
keeps the input side (:class:`GlfwRenderer`) and draws with moderngl into the window's
framebuffer: one program, buffers that grow only when a frame needs more, each command's clip
rectangle cut to the frame's damage (:mod:`app.render.damage`) and skipped where nothing is
left. :meth:`ScreensRenderer.changed` says whether a frame's draw data differ from the last
one's, so the window redraws everything only then.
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

Signature = list[object]
"""What a frame's draw data look like: each list's vertices, indices and commands."""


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
        self._last: Signature = []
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

    def changed(self, draw_data: imgui.ImDrawData) -> bool:
        """Whether ``draw_data`` (after ``imgui.render()``) differ from the last call's, or a
        texture is to change."""
        if any(tex.status != imgui.ImTextureStatus.ok for tex in imgui.get_platform_io().textures):
            self._last = []
            return True
        signature: Signature = [tuple(draw_data.display_size)]
        for commands in draw_data.cmd_lists:
            vertices, indices = commands.vtx_buffer, commands.idx_buffer
            signature.append(
                ctypes.string_at(vertices.data_address(), vertices.size() * imgui.VERTEX_SIZE)
            )
            signature.append(
                ctypes.string_at(indices.data_address(), indices.size() * imgui.INDEX_SIZE)
            )
            signature.extend(
                (tuple(c.clip_rect), c.tex_ref.get_tex_id(), c.elem_count, c.idx_offset)
                for c in commands.cmd_buffer
            )
        changed, self._last = signature != self._last, signature
        return changed

    def render(self, draw_data: imgui.ImDrawData, clip: PixelRect | None = None) -> None:
        """Draw ``draw_data`` into the bound framebuffer, only inside ``clip`` (window pixels,
        GL's bottom-left origin; default: everywhere)."""
        self._update_textures()
        display = self.io.display_size
        scale = self.io.display_framebuffer_scale
        width, height = int(display[0] * scale[0]), int(display[1] * scale[1])
        if width == 0 or height == 0 or (clip is not None and clip.empty):
            return
        draw_data.scale_clip_rects(scale)
        bounds = clip if clip is not None else PixelRect(0, 0, width, height)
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
                box = PixelRect(
                    max(int(left), bounds.x0),
                    max(height - int(bottom), bounds.y0),
                    min(int(right), bounds.x1),
                    min(height - int(top), bounds.y1),
                )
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
