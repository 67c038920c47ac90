"""``laughlab demo`` in its window, without a microphone, and the choice of window or headless.

Xvfb shows the window and a PulseAudio null sink takes the sound; the input device is one that
does not exist, so the recorded participant tells the user's riddle. A scripted user clicks
through both trials (ImGui's input queue) and never closes the window: the demo must end by
itself after the second questionnaire.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_desktop_session import Participant, save_png

from app.commands.demo import wants_window
from app.demo.studies import DEMO_STUDY
from app.demo.window import DATABASE, RecordedParticipant, run_window_demo
from app.desktop import DesktopApp
from experiment import session
from experiment.config import load_config
from experiment.design import ITEMS
from experiment.speech import SpeechCache
from experiment.storage import response_rows

LAUGHLAB = Path(sys.executable).parent / "laughlab"


class DemoUser(Participant):
    """Clicks and answers like the session test's participant; tells nothing, closes nothing."""

    app: DesktopApp | None = None
    telling_shot: bool = False

    def __call__(self, app: DesktopApp) -> None:
        self.app = app
        runner = app.runner
        telling = runner is not None and runner.telling and not self.telling_shot
        if telling and runner is not None and runner.sound.position() > 2.0:  # mid-riddle
            self.telling_shot = True
            image = app.screenshot()
            check_caption(image)
            save_png(image, self.shots / "demo-window.png")
        super().__call__(app)

    def _tell(self, app: DesktopApp) -> None:
        """The recorded participant tells the riddle, not this user."""

    def _act(self, app: DesktopApp, name: str) -> None:
        if name != "goodbye":  # the demo closes its window by itself
            super()._act(app, name)


def check_caption(image: np.ndarray) -> None:
    """The agent is centred and a line of dark text sits under it."""
    height, width, _ = image.shape
    rgb = image.astype(int)
    skin = (rgb[..., 0] > 170) & (rgb[..., 0] - rgb[..., 2] > 40) & (rgb[..., 1] > 120)
    assert skin[:, width // 3 : 2 * width // 3].mean() > 0.05, "agent not centred"
    caption = rgb[int(height * 0.80) :, int(width * 0.2) : int(width * 0.8)]
    assert (caption.max(axis=2) < 90).mean() > 0.004, "no caption under the agent"


def events(app: DesktopApp) -> list[session.LogEntry]:
    assert app.runner is not None
    return [entry for entry in app.runner.machine.log if entry.kind != "ignored"]


@pytest.mark.slow
@pytest.mark.usefixtures("display", "null_sink")
def test_demo_without_microphone_runs_to_its_end(
    speech_cache: SpeechCache, speech_folder: Path, tmp_path: Path
) -> None:
    demo = load_config(DEMO_STUDY)
    config = replace(demo, audio=replace(demo.audio, input_device="no-such-microphone"))
    user = DemoUser(config, speech_cache, tmp_path / "shots")
    out = tmp_path / "demo"
    status = run_window_demo(out, config=config, cache=speech_folder, vsync=False, hook=user)
    assert status == 0
    app = user.app
    assert app is not None
    assert app.mode == "closed"
    assert app.outcome == "completed"
    rows = response_rows(out / DATABASE)
    expected = [(p, c, item) for p, c in ((1, "SL"), (2, "LL")) for item in ITEMS]
    assert [(row[5], row[1], row[2]) for row in rows] == expected
    assert all(row[3] == user.given[(row[5], row[2])] for row in rows)

    runner = app.runner
    assert runner is not None
    assert isinstance(runner.stand_in, RecordedParticipant)
    (told,) = runner.stand_in.told
    log = events(app)
    (trigger,) = [e.what for e in log if isinstance(e.what, session.Triggered)]
    assert trigger.reason == "answer_end"
    assert trigger.latency_s is not None
    assert len(trigger.segments) >= 2
    fired_at = trigger.segments[-1][1] + trigger.latency_s  # the listener's stream time
    assert fired_at > told.answer_end_s
    assert trigger.segments[-1][0] > told.answer_start_s - 0.2  # the answer, heard as such
    after = log[[e.what for e in log].index(trigger) :]
    laughs = [e.what for e in after if isinstance(e.what, session.PlayReaction)]
    assert [(r.kind, r.laugh) for r in laughs] == [("laugh", config.agent.listens_laugh)]
    assert any(isinstance(e.what, session.ReactionFinished) for e in after)
    assert user.telling_shot
    assert "riddle-card" in user.seen
    assert "goodbye" in user.seen
    keep = os.environ.get("LAUGHLAB_SCREENSHOTS")
    if keep:
        shutil.copy(user.shots / "demo-window.png", Path(keep) / "demo-window.png")
        shutil.copy(user.shots / "screen-riddle-card.png", Path(keep) / "demo-window-card.png")


@pytest.mark.parametrize(
    ("display_name", "headless", "window"),
    [(None, False, False), (":0", True, False), (":0", False, True)],
)
def test_window_only_with_a_display_and_not_headless(
    display_name: str | None, headless: bool, window: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    if display_name is None:
        monkeypatch.delenv("DISPLAY", raising=False)
    else:
        monkeypatch.setenv("DISPLAY", display_name)
    assert wants_window(argparse.Namespace(headless=headless)) is window


def test_demo_help_names_both_modes() -> None:
    environment = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    result = subprocess.run(
        [str(LAUGHLAB), "demo", "--help"],
        capture_output=True, text=True, timeout=60, check=False, env=environment,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "--headless" in result.stdout
    assert "display" in result.stdout
