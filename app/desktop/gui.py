"""ImGui in the agent's glfw window: context, fonts, the participants' style, one frame.

The recipe of imgui-bundle's own glfw backend (glfw is imported before imgui_bundle): ImGui
takes the window's input callbacks, and each frame is drawn after the agent, before the swap,
by :class:`~app.desktop.imgui_gl.ScreensRenderer`. A frame's screens are finished
(:meth:`Gui.prepare`) before the agent is drawn: where they differ from the last frame's the
window redraws too; the frame redraws its damage, the screens included.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from app.desktop.fonts import Fonts, load_fonts
from app.render.window import Window

Rect = tuple[float, float, float, float]
"""x, y, width, height in window pixels."""


@dataclass
class Frame:
    """What one frame's screens leave behind: where their controls are (for input tests)."""

    controls: dict[str, Rect] = field(default_factory=dict)


class Gui:
    """The ImGui context over a :class:`~app.render.window.Window`.

    Parameters
    ----------
    window : Window
        Its key, mouse and text callbacks are taken over by ImGui (Esc no longer closes it).
    """

    def __init__(self, window: Window) -> None:
        import glfw  # noqa: F401 -- imgui_bundle's glfw backend needs glfw imported first
        from imgui_bundle import imgui

        from app.desktop.imgui_gl import ScreensRenderer

        self.window = window
        self.context = imgui.create_context()
        io = imgui.get_io()
        io.set_ini_filename(None)  # no imgui.ini left in the lab's working folder
        _, height = window.framebuffer_size
        self.fonts: Fonts = load_fonts(height)
        self.renderer = ScreensRenderer(window.handle, window.ctx)
        apply_style(self.fonts.body)
        self.frame = Frame()
        self._prepared = False

    @property
    def io(self) -> Any:
        from imgui_bundle import imgui

        return imgui.get_io()

    def new_frame(self) -> Frame:
        """Start an ImGui frame (after ``glfw.poll_events``)."""
        from imgui_bundle import imgui

        self.renderer.process_inputs()
        imgui.new_frame()
        self.frame = Frame()
        return self.frame

    def prepare(self) -> None:
        """Finish this frame's screens (after the last ImGui call, before the agent is drawn);
        ask the window to redraw where they changed."""
        from imgui_bundle import imgui

        imgui.render()
        self.window.redraw(self.renderer.changes(imgui.get_draw_data()))
        self._prepared = True

    def render(self) -> None:
        """Draw this frame's windows over what is already in the back buffer, inside the
        window's damage."""
        from imgui_bundle import imgui

        if not self._prepared:
            raise RuntimeError("Gui.prepare() must finish the screens before the agent is drawn")
        self._prepared = False
        self.renderer.render(imgui.get_draw_data(), self.window.damage)

    def close(self) -> None:
        from imgui_bundle import imgui

        self.renderer.shutdown()
        imgui.destroy_context(self.context)


def apply_style(body: float) -> None:
    """A calm light theme with generous spacing, readable from a metre away."""
    from imgui_bundle import imgui

    imgui.style_colors_light()
    style = imgui.get_style()
    unit = body / 28
    style.window_padding = imgui.ImVec2(28 * unit, 24 * unit)
    style.frame_padding = imgui.ImVec2(16 * unit, 10 * unit)
    style.item_spacing = imgui.ImVec2(12 * unit, 12 * unit)
    style.window_rounding = 14 * unit
    style.frame_rounding = 8 * unit
    style.scrollbar_size = 22 * unit
    style.window_border_size = 0.0
    colors = {
        imgui.Col_.window_bg: (0.97, 0.97, 0.96, 0.94),
        imgui.Col_.text: (0.10, 0.11, 0.13, 1.0),
        imgui.Col_.button: (0.22, 0.45, 0.78, 1.0),
        imgui.Col_.button_hovered: (0.28, 0.53, 0.88, 1.0),
        imgui.Col_.button_active: (0.16, 0.36, 0.66, 1.0),
        imgui.Col_.frame_bg: (0.88, 0.89, 0.91, 1.0),
    }
    for index, color in colors.items():
        style.set_color_(index, imgui.ImVec4(*color))
