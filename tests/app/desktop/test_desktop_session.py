"""A whole participant session in the real window, end to end.

Xvfb shows the window, a PulseAudio null sink carries the sound: the agent's speech and laughs
go out to it, and a recorded riddle (espeak-ng) told "into the room" comes back through its
monitor as the microphone. A scripted participant clicks and types through ImGui's input queue
(mouse on some items, keys on others), stops the session halfway through the second trial, and
the same participant is run again: the database must hold the 36 answers, in the plan's
conditions and order, with the ratings given.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from app.desktop import DesktopApp, DesktopOptions, run_desktop
from app.desktop.questionnaire import QuestionnaireState
from app.desktop.screens import AGENT_SHARE
from experiment import session
from experiment.config import StudyConfig, load_config
from experiment.design import ITEMS
from experiment.speech import SpeechCache
from experiment.storage import response_rows

pytestmark = pytest.mark.slow

SETTLE_FRAMES = 8
"""Frames a screen stays before the participant acts (the agent glides aside meanwhile)."""


def screen_name(app: DesktopApp) -> str:
    """A name for what the window shows now."""
    if app.asking_to_stop:
        return "stop"
    if app.mode != "session" or app.runner is None:
        return app.mode
    runner = app.runner
    screen = runner.screen
    if isinstance(screen, session.ShowMessage):
        return screen.kind
    if isinstance(screen, session.ShowRiddle):
        return "riddle-card"
    if isinstance(screen, QuestionnaireState):
        return "questionnaire"
    if runner.listening:
        return "listening"
    state = runner.machine.state
    return {"question": "speaking", "answer": "speaking", "reaction": "reaction"}.get(state, state)


@dataclass
class Participant:
    """Clicks, keys and a told riddle, fed to ImGui's input queue from the frame hook."""

    config: StudyConfig
    cache: SpeechCache
    shots: Path
    stop_at: tuple[int, int] | None = None
    """(trial position, answers given in it) at which the experimenter stops the session."""
    given: dict[tuple[int, str], int] = field(default_factory=dict)
    seen: dict[str, int] = field(default_factory=dict)
    pending: list[tuple[str, object]] = field(default_factory=list)
    person: object = None
    current: str = ""
    since: int = 0

    def __call__(self, app: DesktopApp) -> None:
        name = screen_name(app)
        if name != self.current:
            self.current, self.since = name, app.frames
        settled = app.frames - self.since
        if name in ("speaking", "reaction") and app.runner is not None:
            # the agent mid-sentence or mid-laugh, not at the first frame of it
            playing = app.runner.agent.cue
            if playing is not None and name == "reaction":
                name = "reaction-laugh" if playing.sound is not None else "reaction-smile"
            ready = playing is not None and app.runner.performance_time() > 0.6
        elif name == "questionnaire" and app.runner is not None:
            # three answers in, so the picture shows chosen boxes too
            form = app.runner.screen
            ready = isinstance(form, QuestionnaireState) and len(form.chosen) == 3
        else:
            ready = settled == SETTLE_FRAMES
        if ready and name not in self.seen:
            self.seen[name] = app.frames
            image = app.screenshot()
            check_picture(image, name, app)
            save_png(image, self.shots / f"screen-{name}.png")
        self._release(app)
        # Every fourth frame: ImGui spreads a move, a press and a release over three frames.
        if settled >= SETTLE_FRAMES and not self.pending and settled % 4 == 0:
            self._act(app, name)

    def _release(self, app: DesktopApp) -> None:
        io = app.gui.io
        for kind, value in self.pending:
            if kind == "mouse":
                io.add_mouse_button_event(0, False)
            else:
                io.add_key_event(value, False)
        self.pending = []

    def click(self, app: DesktopApp, control: str) -> None:
        x, y, width, height = app.frame.controls[control]
        io = app.gui.io
        io.add_mouse_pos_event(x + width / 2, y + height / 2)
        io.add_mouse_button_event(0, True)
        self.pending.append(("mouse", 0))

    def key(self, app: DesktopApp, *keys: object) -> None:
        for key in keys:
            app.gui.io.add_key_event(key, True)
            self.pending.append(("key", key))

    def _act(self, app: DesktopApp, name: str) -> None:
        from imgui_bundle import imgui

        if name in ("setup", "welcome", "instruction", "riddle-card"):
            if name == "riddle-card":
                self._tell(app)
            self.click(app, "setup:start" if name == "setup" else "ok")
        elif name == "questionnaire":
            self._answer(app)
        elif name == "goodbye":
            self.key(app, imgui.Key.escape)
        elif name == "stop":
            self.click(app, "abort:confirm")

    def _answer(self, app: DesktopApp) -> None:
        from imgui_bundle import imgui

        runner = app.runner
        assert runner is not None
        assert isinstance(runner.screen, QuestionnaireState)
        state, position = runner.screen, runner.machine.trial.position  # type: ignore[union-attr]
        todo = [q.key for q in state.form.questions if q.key not in state.chosen]
        if self.stop_at == (position, len(ITEMS) - len(todo)):
            self.stop_at = None
            self.key(app, imgui.Key.mod_ctrl, imgui.Key.q)
            return
        if not todo:
            self.click(app, "next")
            return
        item = todo[0]
        rating = 1 + (position * 7 + ITEMS.index(item) * 3) % 5
        self.given[(position, item)] = rating
        if ITEMS.index(item) % 2:  # odd items by keyboard (the focus follows the answers)
            self.key(app, getattr(imgui.Key, f"_{rating}"))
        else:
            self.click(app, f"rating:{item}:{rating}")

    def _tell(self, app: DesktopApp) -> None:
        """Play the riddle on the card into the room, a moment after OK hides it."""
        from scipy.signal import resample_poly

        from experiment.audio_io import AudioOutput
        from experiment.simulate import tell_riddle

        runner = app.runner
        assert runner is not None
        assert runner.machine.trial is not None
        telling = tell_riddle(
            runner.machine.trial.riddle, cache=self.cache, voice="fr+m1", rate=190,
            pause_s=1.0, lead_s=0.8, rng=np.random.default_rng(1),
        )  # fmt: skip
        samples = np.frombuffer(telling.pcm, dtype="<i2") / 32768.0
        if self.person is None:
            self.person = AudioOutput("", sample_rate=48000)
        self.person.play(resample_poly(samples, 3, 1))  # type: ignore[attr-defined]


def save_png(image: np.ndarray, path: Path) -> None:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image).save(path, optimize=True)


def check_picture(image: np.ndarray, name: str, app: DesktopApp) -> None:
    """The agent is in view (skin-coloured pixels) and, on a screen with a panel, text is."""
    height, width, _ = image.shape
    rgb = image.astype(int)
    skin = (rgb[..., 0] > 170) & (rgb[..., 0] - rgb[..., 2] > 40) & (rgb[..., 1] > 120)
    assert skin.mean() > 0.02, f"{name}: no agent in the picture"
    if name in ("speaking", "listening", "reaction-smile", "reaction-laugh"):
        assert skin[:, width // 3 : 2 * width // 3].mean() > 0.05, f"{name}: agent not centred"
        return
    panel = rgb[int(height * 0.1) : int(height * 0.9), int(width * (AGENT_SHARE + 0.03)) :]
    dark = (panel.max(axis=2) < 90).mean()
    assert dark > 0.004, f"{name}: no text in the panel ({dark:.4f})"


def run_participant(config: StudyConfig, db: Path, participant: Participant, folder: Path) -> str:
    options = DesktopOptions(cache=folder, vsync=False)
    result = run_desktop(config, "P01", db, options, hook=participant)
    return result.outcome


@pytest.mark.usefixtures("display", "null_sink")
def test_whole_session_with_a_stop_and_a_resume(
    quick_config: StudyConfig,
    monkeypatch: pytest.MonkeyPatch,
    speech_cache: SpeechCache,
    speech_folder: Path,
    tmp_path: Path,
) -> None:
    target = os.environ.get("LAUGHLAB_SCREENSHOTS")
    keep = Path(target).resolve() if target else None
    # Relative names, as a lab types them (and as the setup screen's picture shows them).
    monkeypatch.chdir(tmp_path)
    shutil.copy(quick_config.path, "quick-fr.toml")
    quick_config = load_config("quick-fr.toml")
    db = Path("riddles-fr.db")
    shots = tmp_path / "shots"
    first = Participant(quick_config, speech_cache, shots, stop_at=(2, 4))
    assert run_participant(quick_config, db, first, speech_folder) == "aborted"
    rows = response_rows(db)
    assert len(rows) == 9 + 4
    assert {row[5] for row in rows} == {1, 2}

    second = Participant(quick_config, speech_cache, shots)
    assert run_participant(quick_config, db, second, speech_folder) == "completed"
    rows = response_rows(db)
    assert len(rows) == 36
    conditions = ("SS", "LS", "SL", "LL")  # participant #1 gets order 1
    expected = [(p, conditions[p - 1], item) for p in range(1, 5) for item in ITEMS]
    assert [(row[5], row[1], row[2]) for row in rows] == expected
    given = {**first.given, **second.given}
    assert all(row[3] == given[(row[5], row[2])] for row in rows)
    assert {row[0] for row in rows} == {"P01"}
    for name in ("setup", "welcome", "instruction", "speaking", "reaction-smile",
                 "reaction-laugh", "questionnaire",
                 "riddle-card", "listening", "stop", "goodbye"):  # fmt: skip
        assert name in first.seen or name in second.seen, name
    if keep is not None:
        for picture in shots.glob("screen-*.png"):
            shutil.copy(picture, keep / picture.name)
