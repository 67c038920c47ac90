"""The agent's colours: a frozen value so a study can configure its look explicitly."""

from __future__ import annotations

from dataclasses import dataclass


def srgb(red: int, green: int, blue: int) -> tuple[float, float, float]:
    """An 8-bit sRGB colour as linear RGB (the shaders light in linear space)."""

    def linear(channel: int) -> float:
        c = channel / 255.0
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    return (linear(red), linear(green), linear(blue))


@dataclass(frozen=True, slots=True)
class Style:
    """Linear-RGB albedos of the agent's materials (build them with :func:`srgb`)."""

    skin: tuple[float, float, float] = srgb(236, 196, 170)
    blush: tuple[float, float, float] = srgb(236, 160, 145)
    lips: tuple[float, float, float] = srgb(196, 112, 110)
    hair: tuple[float, float, float] = srgb(92, 58, 38)
    brows: tuple[float, float, float] = srgb(84, 56, 40)
    iris: tuple[float, float, float] = srgb(110, 78, 48)
    sclera: tuple[float, float, float] = srgb(236, 232, 226)
    lashes: tuple[float, float, float] = srgb(40, 28, 24)
    teeth: tuple[float, float, float] = srgb(238, 232, 218)
    gums: tuple[float, float, float] = srgb(196, 104, 104)
    mouth: tuple[float, float, float] = srgb(120, 40, 44)
    tongue: tuple[float, float, float] = srgb(196, 96, 98)
    top: tuple[float, float, float] = srgb(70, 118, 140)
    top_trim: tuple[float, float, float] = srgb(236, 232, 222)
    background_top: tuple[float, float, float] = srgb(214, 220, 226)
    background_bottom: tuple[float, float, float] = srgb(168, 178, 190)
