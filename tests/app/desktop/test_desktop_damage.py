"""The desktop window redraws only its damage: after many such frames, and after a hover
changes one button, it shows what a whole frame draws, screens and agent alike."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.agent.model import build_agent
from app.desktop.app import DesktopApp
from app.desktop.gui import Gui
from app.desktop.setup import SetupState
from app.desktop.sound import Sound
from app.render.damage import PixelRect
from app.render.window import Window, WindowOptions
from experiment.config import StudyConfig
from experiment.speech import SpeechCache
from experiment.storage import StudyDatabase


class HeldClock:
    """The session's time, moved only by the test."""

    def __init__(self) -> None:
        self.seconds = 0.0

    def now(self) -> float:
        return self.seconds


@pytest.mark.usefixtures("display")
def test_frames_redrawn_in_part_equal_a_whole_frame(
    quick_config: StudyConfig, speech_cache: SpeechCache, tmp_path: Path
) -> None:
    window = Window(build_agent(), WindowOptions(size=(640, 360), vsync=False))
    gui, sound = Gui(window), Sound(sample_rate=48000, frame_ms=30)
    db = StudyDatabase(tmp_path / "study.db", study=quick_config.name)
    clock, shots = HeldClock(), []
    try:
        assert window.partial is not None, "Xvfb's GLX offers glXCopySubBufferMESA"
        setup = SetupState(quick_config, db, "P01", sound)
        app = DesktopApp(window, gui, window.renderer.model, setup, cache=speech_cache, clock=clock)
        for _ in range(90):  # the agent glides aside for the panel, then idles and blinks
            clock.seconds += 1 / 30
            app.step()
        assert len(window.damage) == 1
        assert 0 < window.damage[0].area < 0.8 * 640 * 360, window.damage  # the agent's part
        app.step(lambda app: shots.append(app.screenshot()))
        window.redraw_all()
        app.step(lambda app: shots.append(app.screenshot()))
        assert window.damage == (PixelRect(0, 0, 640, 360),)
        x, y, width, height = app.frame.controls["setup:load"]
        gui.io.add_mouse_pos_event(x + width / 2, y + height / 2)
        app.step(lambda app: shots.append(app.screenshot()))  # the button lights up
        beside: tuple[PixelRect, ...] = window.damage[1:]  # after the agent's, the button's part
        column, row = int(x + width / 2), int(360 - y - height / 2)
        assert any(PixelRect(column, row, column + 1, row + 1).intersect(r).area for r in beside)
        assert sum(r.area for r in window.damage) < 0.8 * 640 * 360, window.damage
        window.redraw_all()
        app.step(lambda app: shots.append(app.screenshot()))
    finally:
        sound.close()
        gui.close()
        window.close()
        db.close()
    np.testing.assert_array_equal(shots[0], shots[1])
    assert np.abs(shots[2].astype(int) - shots[0].astype(int)).max() > 30  # the hover shows
    np.testing.assert_array_equal(shots[2], shots[3])
