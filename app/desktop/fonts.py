"""The participants' typeface: DejaVu Sans (Latin-1 and far beyond), at large sizes.

ImGui's built-in font is small and ASCII-only; participants read French (é, è, à, ç, « »). The
font files ship in ``assets/fonts/`` with their licence. ImGui ≥ 1.92 rasterises glyphs on
demand, so every character of the TTF is available without declaring glyph ranges.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from synthesis.resources import ASSETS

FONT_DIR = ASSETS / "fonts"
REGULAR = FONT_DIR / "DejaVuSans.ttf"
BOLD = FONT_DIR / "DejaVuSans-Bold.ttf"


@dataclass(frozen=True, slots=True)
class Fonts:
    """The loaded fonts and the pixel sizes the screens use."""

    regular: Any
    bold: Any
    body: float
    title: float
    small: float


def body_size(height: int) -> float:
    """Body text size (px) for a window ``height`` px high: 28 px at 720 px, never below 20."""
    return max(20.0, round(height * 28 / 720))


def load_fonts(height: int) -> Fonts:
    """Add the regular and bold faces to the current ImGui context's atlas."""
    from imgui_bundle import imgui

    size = body_size(height)
    atlas = imgui.get_io().fonts
    regular = atlas.add_font_from_file_ttf(str(REGULAR), size)
    bold = atlas.add_font_from_file_ttf(str(BOLD), size)
    imgui.get_io().font_default = regular
    return Fonts(regular, bold, size, round(size * 1.2), max(16.0, round(size * 0.72)))
