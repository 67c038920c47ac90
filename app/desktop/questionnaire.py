"""The questionnaire screen: nine items, each a five-point scale of labelled boxes.

Mouse: click a box. Keyboard: ↑/↓ (or Tab) move between items, 1–5 or ←/→ choose, Enter goes
on. The "Next" button works only once every item has an answer; each choice is sent at once
(and stored at once by the session), and a changed choice replaces the earlier one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.desktop.fonts import Fonts
from app.desktop.gui import Frame
from app.desktop.screens import ScreenLayout, enter_pressed
from app.desktop.widgets import MUTED, button, font, panel, vec2, vec4, wrapped
from experiment.session import ShowQuestionnaire

FOCUS = (0.22, 0.45, 0.78, 0.12)


@dataclass
class QuestionnaireState:
    """The screen's own state: the item with keyboard focus and the choices shown."""

    form: ShowQuestionnaire
    focus: int = 0
    chosen: dict[str, int] = field(default_factory=dict)
    scroll_to_focus: bool = False

    @property
    def complete(self) -> bool:
        return all(q.key in self.chosen for q in self.form.questions)


@dataclass(frozen=True, slots=True)
class QuestionnaireInput:
    """What the participant did this frame: a choice ``(item, rating)`` and/or Next."""

    choice: tuple[str, int] | None = None
    next: bool = False


def _keyboard(state: QuestionnaireState) -> tuple[str, int] | None:
    from imgui_bundle import imgui

    questions = state.form.questions
    moves = {imgui.Key.down_arrow: 1, imgui.Key.tab: 1, imgui.Key.up_arrow: -1}
    for key, step in moves.items():
        if imgui.is_key_pressed(key):
            state.focus = min(max(state.focus + step, 0), len(questions) - 1)
            state.scroll_to_focus = True
    item = questions[state.focus].key
    for rating in range(1, 6):
        digit = getattr(imgui.Key, f"_{rating}")
        keypad = getattr(imgui.Key, f"keypad{rating}")
        if imgui.is_key_pressed(digit, False) or imgui.is_key_pressed(keypad, False):
            return item, rating
    current = state.chosen.get(item)
    if imgui.is_key_pressed(imgui.Key.right_arrow):
        return item, min(5, (current or 2) + 1)
    if imgui.is_key_pressed(imgui.Key.left_arrow):
        return item, max(1, (current or 4) - 1)
    return None


def _item(frame: Frame, fonts: Fonts, state: QuestionnaireState, index: int) -> int | None:
    """One item: its question and five boxes; the rating clicked, if any."""
    from imgui_bundle import imgui

    question = state.form.questions[index]
    top = imgui.get_cursor_screen_pos()
    with font(fonts.regular, fonts.body):
        wrapped(f"{index + 1}. {question.text}")
    spacing = imgui.get_style().item_spacing.x
    width = (imgui.get_content_region_avail().x - 4 * spacing) / 5
    clicked = None
    # Narrow padding: "Moyennement" and "Parfaitement" must fit a fifth of the panel.
    imgui.push_style_var(imgui.StyleVar_.frame_padding, vec2(4.0, 6.0))
    with font(fonts.regular, fonts.small * 0.95):
        for rating, label in enumerate(question.labels, start=1):
            if rating > 1:
                imgui.same_line()
            selected = state.chosen.get(question.key) == rating
            key = f"rating:{question.key}:{rating}"
            if button(frame, key, label, (width, fonts.small * 2.4), selected=selected):
                clicked = rating
    imgui.pop_style_var()
    if index == state.focus:
        bottom = imgui.get_item_rect_max()
        left = imgui.get_window_pos().x + 6
        right = left + imgui.get_window_width() - 12 - imgui.get_style().scrollbar_size
        draw = imgui.get_window_draw_list()
        color = imgui.get_color_u32(vec4(FOCUS))
        draw.add_rect_filled(vec2(left, top.y - 6), vec2(right, bottom.y + 6), color, 8.0)
        if state.scroll_to_focus:
            imgui.set_scroll_here_y(0.5)
            state.scroll_to_focus = False
    imgui.dummy(vec2(0, fonts.body * 0.35))
    return clicked


def questionnaire(
    frame: Frame, fonts: Fonts, layout: ScreenLayout, state: QuestionnaireState
) -> QuestionnaireInput:
    """Draw the questionnaire for one frame."""
    from imgui_bundle import imgui

    choice = _keyboard(state)
    by_keyboard = choice is not None
    # One window per trial: each questionnaire opens scrolled to its first item.
    with panel(f"questionnaire{state.form.position}", layout.panel, scroll=True):
        with font(fonts.bold, fonts.title):
            wrapped(state.form.title)
        imgui.dummy(vec2(0, fonts.body * 0.3))
        for index in range(len(state.form.questions)):
            rating = _item(frame, fonts, state, index)
            if rating is not None:
                choice = (state.form.questions[index].key, rating)
                state.focus, by_keyboard = index, False
        answered = sum(q.key in state.chosen for q in state.form.questions)
        total = len(state.form.questions)
        with font(fonts.regular, fonts.small):
            wrapped(f"{answered} / {total}", color=MUTED)
        with font(fonts.bold, fonts.body):
            pressed = button(
                frame, "next", state.form.ok, layout.button_size(fonts), enabled=state.complete
            )
    if choice is not None:
        state.chosen[choice[0]] = choice[1]
        if state.focus < total - 1 and choice[0] == state.form.questions[state.focus].key:
            state.focus += 1
            # Only keyboard answers scroll: a scroll under a clicking mouse would put the next
            # item's box where a quick second click lands.
            state.scroll_to_focus = by_keyboard
    go = state.complete and (pressed or enter_pressed())
    return QuestionnaireInput(choice, go)
