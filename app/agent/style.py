"""The agent's look: colours and proportions in a frozen value, and the two shipped styles.

A :class:`Style` changes only the agent's surfaces — the skin's colours, the jaw's and neck's
width, the shoulders, the hair's cut, the brows' weight — never its rig: every style has the
same joints, the same FAP regions and the same landmarks, so every animation plays on every
style unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

from experiment.agent_style import AgentStyleName

HairCut = Literal["bob", "short"]


def srgb(red: int, green: int, blue: int) -> tuple[float, float, float]:
    """An 8-bit sRGB colour as linear RGB (the shaders light in linear space)."""

    def linear(channel: int) -> float:
        c = channel / 255.0
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    return (linear(red), linear(green), linear(blue))


@dataclass(frozen=True, slots=True)
class Style:
    """Linear-RGB albedos of the agent's materials (build them with :func:`srgb`) and the
    proportions that differ between agents.

    Parameters
    ----------
    name : str
        The style's name in the study configuration and on the command line.
    jaw : float
        How much wider the jaw and the chin are on each side than the shipped female's (m).
    neck : float
        Factor on the neck's radii.
    shoulders : float
        Factor on the torso's width at the shoulders (the arms move out with them).
    hair_cut : str
        ``"bob"`` (chin-length, two layers) or ``"short"`` (close to the skull, ears free).
    brow_weight : float
        Factor on the brows' height (thickness).
    stubble : float
        Shadow of a shaven beard on the jaw, upper lip and chin, 0 (none) to 1.
    """

    name: AgentStyleName = "female"
    jaw: float = 0.0
    neck: float = 1.0
    shoulders: float = 1.0
    hair_cut: HairCut = "bob"
    brow_weight: float = 1.0
    stubble: float = 0.0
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


STYLES: Final[dict[AgentStyleName, Style]] = {
    "female": Style(),
    "male": Style(
        name="male",
        jaw=0.0065,
        neck=1.14,
        shoulders=1.1,
        hair_cut="short",
        brow_weight=1.45,
        stubble=0.8,
        skin=srgb(226, 184, 156),
        blush=srgb(222, 160, 140),
        lips=srgb(190, 118, 112),
        hair=srgb(62, 44, 32),
        brows=srgb(58, 40, 30),
        iris=srgb(78, 96, 104),
        lashes=srgb(36, 26, 22),
        top=srgb(86, 96, 78),
    ),
}
"""The shipped agents by name (:data:`~experiment.agent_style.AGENT_STYLES`)."""


def style_named(name: AgentStyleName) -> Style:
    """The shipped style called ``name`` (one of :data:`~experiment.agent_style.AGENT_STYLES`)."""
    return STYLES[name]
