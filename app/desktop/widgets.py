"""Small ImGui building blocks shared by the screens: panels, buttons that say where they are."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from app.desktop.gui import Frame, Rect

WHITE = (1.0, 1.0, 1.0, 1.0)
MUTED = (0.35, 0.37, 0.42, 1.0)
WARNING = (0.72, 0.16, 0.12, 1.0)
GOOD = (0.12, 0.50, 0.22, 1.0)


def vec2(x: float, y: float) -> Any:
    from imgui_bundle import imgui

    return imgui.ImVec2(x, y)


def vec4(color: tuple[float, float, float, float]) -> Any:
    from imgui_bundle import imgui

    return imgui.ImVec4(*color)


@contextmanager
def panel(name: str, rect: Rect, *, scroll: bool = False, fit: bool = False) -> Iterator[None]:
    """A fixed, undecorated window at ``rect`` (no title, not movable, not saved).

    ``fit``: as tall as its content, centred vertically on ``rect`` instead of filling it.
    """
    from imgui_bundle import imgui

    flags = (
        imgui.WindowFlags_.no_title_bar
        | imgui.WindowFlags_.no_resize
        | imgui.WindowFlags_.no_move
        | imgui.WindowFlags_.no_collapse
        | imgui.WindowFlags_.no_saved_settings
    )
    if not scroll:
        flags |= imgui.WindowFlags_.no_scrollbar | imgui.WindowFlags_.no_scroll_with_mouse
    x, y, width, height = rect
    if fit:
        flags |= imgui.WindowFlags_.always_auto_resize
        imgui.set_next_window_pos(vec2(x, y + height / 2), 0, vec2(0.0, 0.5))
        imgui.set_next_window_size_constraints(vec2(width, 0.0), vec2(width, height))
    else:
        imgui.set_next_window_pos(vec2(x, y))
        imgui.set_next_window_size(vec2(width, height))
    imgui.begin(name, None, flags)
    try:
        yield
    finally:
        imgui.end()


@contextmanager
def font(face: Any, size: float) -> Iterator[None]:
    from imgui_bundle import imgui

    imgui.push_font(face, size)
    try:
        yield
    finally:
        imgui.pop_font()


def last_rect() -> Rect:
    """Screen rectangle of the last item drawn."""
    from imgui_bundle import imgui

    low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    return (low.x, low.y, high.x - low.x, high.y - low.y)


def button(
    frame: Frame,
    key: str,
    label: str,
    size: tuple[float, float],
    *,
    enabled: bool = True,
    selected: bool = True,
) -> bool:
    """A button recorded in ``frame.controls[key]``; ``selected`` draws it filled."""
    from imgui_bundle import imgui

    colors = 0
    if not selected:
        imgui.push_style_color(imgui.Col_.button, vec4((0.86, 0.87, 0.90, 1.0)))
        imgui.push_style_color(imgui.Col_.button_hovered, vec4((0.76, 0.82, 0.92, 1.0)))
        colors = 2
    else:
        imgui.push_style_color(imgui.Col_.text, vec4(WHITE))
        colors = 1
    imgui.begin_disabled(not enabled)
    clicked = imgui.button(f"{label}##{key}", vec2(*size))
    imgui.end_disabled()
    imgui.pop_style_color(colors)
    frame.controls[key] = last_rect()
    return bool(clicked) and enabled


def wrapped(text: str, *, color: tuple[float, float, float, float] | None = None) -> None:
    """Text wrapped at the window's right edge."""
    from imgui_bundle import imgui

    if color is not None:
        imgui.push_style_color(imgui.Col_.text, vec4(color))
    imgui.text_wrapped(text)
    if color is not None:
        imgui.pop_style_color()


def centered_x(width: float) -> None:
    """Move the cursor so an item ``width`` px wide is centred in the window."""
    from imgui_bundle import imgui

    avail = imgui.get_content_region_avail().x
    imgui.set_cursor_pos_x(imgui.get_cursor_pos_x() + max(0.0, (avail - width) / 2))
