"""Benchmark of the desktop window: frames per second with the ImGui screens and the live agent.

- ``window_fps``: median frames per second of the real loop (:class:`~app.desktop.DesktopApp`,
  setup screen over the idle agent, vsync off) in a 1280×720 window under a private Xvfb with
  Mesa's llvmpipe. Skipped (no key) where Xvfb or a GL window is not available.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

WARMUP_FRAMES = 20


def _measure(frames: int) -> float:
    from app.agent.model import build_agent
    from app.desktop.app import DesktopApp
    from app.desktop.gui import Gui
    from app.desktop.setup import SetupState
    from app.desktop.sound import Sound
    from app.render.window import Window, WindowOptions
    from experiment.config import load_config
    from experiment.speech import SpeechCache
    from experiment.storage import StudyDatabase
    from synthesis.resources import ASSETS

    config = load_config(ASSETS / "studies" / "riddles-fr.toml")
    model = build_agent()
    with tempfile.TemporaryDirectory() as folder:
        db = StudyDatabase(Path(folder) / "bench.db", study=config.name)
        window = Window(model, WindowOptions(size=(1280, 720), vsync=False))
        gui = Gui(window)
        sound = Sound(sample_rate=48000, frame_ms=30)
        try:
            setup = SetupState(config, db, "P01", sound)
            app = DesktopApp(window, gui, model, setup, cache=SpeechCache(folder))
            stamps: list[float] = []
            for _ in range(WARMUP_FRAMES + frames):
                app.step()
                stamps.append(time.perf_counter())
        finally:
            sound.close()
            gui.close()
            window.close()
            db.close()
    durations = np.diff(stamps[WARMUP_FRAMES:])
    return 1.0 / float(np.median(durations))


def _measure_apart(frames: int, display: str) -> float:
    """:func:`_measure` in a child process on ``display``: Mesa refuses a GLX window in a
    process that has already made an EGL context (the offscreen benchmarks run before this)."""
    code = f"from app.benchmarks.desktop import _measure; print(_measure({int(frames)}))"
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
        env={**os.environ, "DISPLAY": display},
    )
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"the window process failed ({last})")
    return float(done.stdout.strip().splitlines()[-1])


def run(quick: bool) -> dict[str, Any]:
    from app.benchmarks.display import virtual_display
    from app.errors import CommandError

    try:
        with virtual_display() as display:
            frames = 120 if quick else 600
            return {
                "window_fps": _measure_apart(frames, display),
                "repetitions": {"window_fps": frames - 1},  # frame-to-frame intervals
            }
    except (CommandError, RuntimeError, subprocess.SubprocessError) as error:
        print(f"bench: window_fps not measured: {error}", file=sys.stderr)
        return {}
