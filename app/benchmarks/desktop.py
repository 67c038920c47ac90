"""Benchmark of the desktop window: frames per second with the ImGui screens and the live agent.

- ``window_fps``: median frames per second of the real loop (:class:`~app.desktop.DesktopApp`,
  setup screen over the idle agent, vsync off) in a 1280×720 window under a private Xvfb with
  Mesa's llvmpipe, the agent at its adaptive render scale (:mod:`app.render.scaled`);
  ``window_render_scale`` the scale it settled on; ``window_fps_full`` the same loop at scale
  1.0, measured in turns with it (:mod:`app.benchmarks.scale_ab`); ``window_fps_low1`` and
  ``window_fps_low1_full`` the 1 % lows (the 1st percentile of per-frame fps) of each.
  Skipped (no keys) where Xvfb or a GL window is not available.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

WARMUP_FRAMES = 20


def _measure(frames: int) -> dict[str, float]:
    from app.agent.model import build_agent
    from app.benchmarks.scale_ab import ScaleComparison, compare_scales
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
            for _ in range(WARMUP_FRAMES):
                app.step()
            measured = compare_scales(window, app.step, frames)
        finally:
            sound.close()
            gui.close()
            window.close()
            db.close()
    return {
        "window_fps": ScaleComparison.fps(measured.adaptive),
        "window_fps_full": ScaleComparison.fps(measured.full),
        "window_fps_low1": ScaleComparison.low_fps(measured.adaptive),
        "window_fps_low1_full": ScaleComparison.low_fps(measured.full),
        "window_render_scale": measured.scale,
    }


def _measure_apart(frames: int, display: str) -> dict[str, float]:
    """:func:`_measure` in a child process on ``display``: Mesa refuses a GLX window in a
    process that has already made an EGL context (the offscreen benchmarks run before this)."""
    code = (
        "import json; from app.benchmarks.desktop import _measure;"
        f" print(json.dumps(_measure({int(frames)})))"
    )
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
    return {key: float(value) for key, value in json.loads(done.stdout.splitlines()[-1]).items()}


def run(quick: bool) -> dict[str, Any]:
    from app.benchmarks.display import virtual_display
    from app.benchmarks.scale_ab import BLOCKS
    from app.errors import CommandError

    try:
        with virtual_display() as display:
            frames = 120 if quick else 600
            figures: dict[str, Any] = _measure_apart(frames, display)
            counted = BLOCKS * max(2, frames // BLOCKS)  # frame-to-frame intervals per mode
            figures["repetitions"] = {key: counted for key in figures if "fps" in key}
            return figures
    except (CommandError, RuntimeError, subprocess.SubprocessError) as error:
        print(f"bench: window_fps not measured: {error}", file=sys.stderr)
        return {}
