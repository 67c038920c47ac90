"""The participant's screens, drawn over the live agent: messages, the riddle card, the end.

Each function draws one frame of its screen and says what the participant did in it. Panels
sit to the right of the agent (:func:`layout`), which stays in view on every screen. Enter
works like a click on the screen's button, for participants who prefer the keyboard.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from app.desktop.fonts import Fonts
from app.desktop.gui import Frame, Rect
from app.desktop.widgets import MUTED, button, centered_x, font, panel, vec2, wrapped
from experiment.session import ShowRiddle

AGENT_SHARE = 0.40
"""Fraction of the window's width the agent keeps while a panel is shown."""


@dataclass(frozen=True, slots=True)
class ScreenLayout:
    """Where the agent and the panels go in a window of ``size`` pixels."""

    size: tuple[int, int]

    @property
    def panel(self) -> Rect:
        width, height = self.size
        return (width * AGENT_SHARE, height * 0.05, width * (0.97 - AGENT_SHARE), height * 0.90)

    def button_size(self, fonts: Fonts) -> tuple[float, float]:
        return (max(160.0, fonts.body * 7), fonts.body * 2.0)


def enter_pressed() -> bool:
    from imgui_bundle import imgui

    return imgui.is_key_pressed(imgui.Key.enter, False) or imgui.is_key_pressed(
        imgui.Key.keypad_enter, False
    )


def message(frame: Frame, fonts: Fonts, layout: ScreenLayout, text: str, ok: str | None) -> bool:
    """A message with an OK button (welcome, instruction) or without (goodbye); True on OK."""
    from imgui_bundle import imgui

    with panel("message", layout.panel, fit=True):
        with font(fonts.regular, fonts.title if ok is None else fonts.body):
            wrapped(text)
        if ok is None:
            return False
        imgui.dummy(vec2(0, fonts.body * 0.5))
        size = layout.button_size(fonts)
        centered_x(size[0])
        with font(fonts.bold, fonts.body):
            clicked = button(frame, "ok", ok, size)
    return clicked or enter_pressed()


def riddle_card(frame: Frame, fonts: Fonts, layout: ScreenLayout, card: ShowRiddle) -> bool:
    """The riddle the participant will tell: the instruction, its two lines, OK."""
    from imgui_bundle import imgui

    with panel("riddle", layout.panel, fit=True):
        with font(fonts.regular, fonts.body):
            wrapped(card.instruction)
        imgui.separator()
        imgui.dummy(vec2(0, fonts.body * 0.3))
        with font(fonts.bold, fonts.title):
            for line in card.lines:
                wrapped(line)
        imgui.dummy(vec2(0, fonts.body * 0.5))
        size = layout.button_size(fonts)
        centered_x(size[0])
        with font(fonts.bold, fonts.body):
            clicked = button(frame, "ok", card.ok, size)
    return clicked or enter_pressed()


AbortChoice = Literal["abort", "continue"]


def abort_confirmation(
    frame: Frame, fonts: Fonts, layout: ScreenLayout, answered: int
) -> AbortChoice | None:
    """The experimenter's "stop here?" question; the answers given so far are kept."""
    from imgui_bundle import imgui

    with panel("abort", layout.panel, fit=True):
        with font(fonts.bold, fonts.title):
            wrapped("Stop the session?")
        with font(fonts.regular, fonts.body):
            wrapped(
                f"The {answered} answers given so far are saved. Run the same command again "
                "to resume at the first unanswered riddle."
            )
        imgui.dummy(vec2(0, fonts.body * 0.4))
        width, height = layout.button_size(fonts)
        with font(fonts.bold, fonts.body):
            keep = button(frame, "abort:continue", "Continue", (width, height))
            imgui.same_line()
            stop = button(frame, "abort:confirm", "Stop session", (width * 1.2, height))
        with font(fonts.regular, fonts.small):
            wrapped("Enter: stop · Esc: continue", color=MUTED)
    if stop or enter_pressed():
        return "abort"
    if keep or imgui.is_key_pressed(imgui.Key.escape, False):
        return "continue"
    return None
