"""The experimenter's setup screen: study, participant, their order, sound devices, start.

Shown before the participant sits down. The participant ID is checked as it is typed, and the
screen says what the session will be: a new participant's number and condition order, or where
a returning one resumes. Sound devices can be changed; the microphone's level moves live and
the test-sound button plays two notes through the chosen output.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from app.desktop.fonts import Fonts
from app.desktop.gui import Frame
from app.desktop.screens import ScreenLayout, enter_pressed
from app.desktop.sound import Sound, check_tone, device_names
from app.desktop.widgets import GOOD, MUTED, WARNING, button, font, panel, vec2, wrapped
from experiment.config import StudyConfig, load_config
from experiment.errors import ExperimentError
from experiment.plan import check_participant_id, make_plan
from experiment.storage import StudyDatabase

HOTKEYS = (
    ("Ctrl+R", "react now (while the agent listens)"),
    ("Ctrl+K", "skip the reaction (while the agent listens)"),
    ("Esc / Ctrl+Q", "stop the session (asks first; answers are kept)"),
    ("F11", "fullscreen on/off"),
)
"""The experimenter's keys during a session."""


def describe(db: StudyDatabase, config: StudyConfig, participant: str) -> tuple[bool, str]:
    """Whether ``participant`` can start, and what their session will be."""
    try:
        check_participant_id(participant)
    except ExperimentError as error:
        return False, str(error)
    problem = db.design_problem(config)
    if problem is not None:
        return False, problem
    holder = db.held_elsewhere(participant)
    if holder is not None:
        return False, db.busy_message(holder)
    record = db.participant(participant)
    if record is None:
        number = db.next_number()
        plan = make_plan(config, participant, number)
        order = f"order {plan.order}" if plan.order else "order assigned in the study file"
        return True, f"new participant #{number}, {order}: {' '.join(plan.conditions)}"
    conditions = " ".join(record.conditions)
    if record.finished:
        return False, f"{participant} has finished the study ({conditions})"
    resume = db.resume_position(participant)
    return True, f"returning participant #{record.number}: {conditions}, resumes at trial {resume}"


@dataclass
class SetupState:
    """What the experimenter has chosen so far."""

    config: StudyConfig
    db: StudyDatabase
    participant: str
    sound: Sound
    study_text: str = ""
    fullscreen: bool = False
    error: str = ""
    studies: list[Path] = field(default_factory=list)
    described: tuple[object, tuple[bool, str]] = (None, (False, ""))
    open_database: Callable[[StudyConfig], StudyDatabase] | None = None
    """Opens the database of another study chosen on the screen (None: no switching)."""

    def __post_init__(self) -> None:
        self.study_text = str(self.config.path)
        folder = Path(self.config.path).parent
        self.studies = sorted(folder.glob("*.toml"))


def _study(frame: Frame, state: SetupState) -> StudyConfig | None:
    """The study file row and the language choice; a newly chosen configuration, if any."""
    from imgui_bundle import imgui

    config = state.config
    wrapped(f"Study {config.name} ({config.language}), database {state.db.path}")
    _, state.study_text = imgui.input_text("study file", state.study_text)
    imgui.same_line()
    chosen: str | None = state.study_text if button(frame, "setup:load", "Load", (0, 0)) else None
    if imgui.begin_combo("language", f"{config.language} ({Path(config.path).name})"):
        for path in state.studies:
            if imgui.selectable(path.name, path == Path(config.path))[0]:
                chosen = str(path)
        imgui.end_combo()
    if chosen is None:
        return None
    try:
        return load_config(chosen)
    except ExperimentError as error:
        state.error = str(error)
        return None


def _switch(state: SetupState, config: StudyConfig) -> None:
    if state.open_database is None:
        state.error = "this session's study is fixed (--db was given)"
        return
    try:
        database = state.open_database(config)
    except ExperimentError as error:
        state.error = str(error)
        return
    state.db.close()
    state.config, state.db, state.error = config, database, ""
    state.study_text = str(config.path)


def _devices(frame: Frame, state: SetupState) -> None:
    from imgui_bundle import imgui

    sound = state.sound
    for kind, current in (("output", sound.output_device), ("input", sound.input_device)):
        if imgui.begin_combo(f"{kind} device", current or "system default"):
            for name in ["", *device_names(kind)]:  # type: ignore[arg-type]
                if imgui.selectable(name or "system default", name == current)[0]:
                    (sound.open_output if kind == "output" else sound.open_input)(name)
            imgui.end_combo()
    if button(frame, "setup:test", "Play test sound", (0, 0), enabled=sound.output is not None):
        sound.play(check_tone(sound.sample_rate))
    imgui.same_line()
    level = min(1.0, max(0.0, (sound.level_dbfs + 60.0) / 60.0))
    imgui.progress_bar(level, vec2(-1, 0), f"microphone {sound.level_dbfs:.0f} dBFS")
    for problem in (sound.output_error, sound.input_error):
        if problem:
            wrapped(problem, color=WARNING)


def draw_setup(frame: Frame, fonts: Fonts, layout: ScreenLayout, state: SetupState) -> bool:
    """One frame of the setup screen; True when the experimenter starts the session."""
    from imgui_bundle import imgui

    state.sound.microphone_frames()  # keeps the level meter live
    with panel("setup", layout.panel, scroll=True):
        with font(fonts.bold, fonts.body):
            wrapped("laughlab: session setup")
        with font(fonts.regular, fonts.small):
            loaded = _study(frame, state)
            if loaded is not None:
                _switch(state, loaded)
            _, state.participant = imgui.input_text("participant ID", state.participant)
            key = (state.participant, str(state.db.path), str(state.config.path))
            if state.described[0] != key:  # the database is only asked when something changed
                state.described = (key, describe(state.db, state.config, state.participant))
            ready, what = state.described[1]
            wrapped(what, color=GOOD if ready else WARNING)
            _devices(frame, state)
            _, state.fullscreen = imgui.checkbox("fullscreen", state.fullscreen)
            wrapped("   ".join(f"{key}: {meaning}" for key, meaning in HOTKEYS), color=MUTED)
            if state.error:
                wrapped(state.error, color=WARNING)
        with font(fonts.bold, fonts.body):
            start = button(
                frame, "setup:start", "Start session", layout.button_size(fonts), enabled=ready
            )
    return ready and (start or enter_pressed())
