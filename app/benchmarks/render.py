"""Rendering benchmarks: the full agent per frame offscreen (EGL) and in a window (Xvfb).

``render_frame_ms_median`` / ``render_frame_ms_p95``: one laughing frame at 1280×720 with a
different pose each time (FAP values and joint matrices uploaded), drawn and read back, without
MSAA (what the window runs). ``window_fps_agent``: frames per second of the window's main loop under
a private Xvfb, measured in a child process (a GLX window cannot share a process with EGL).
``ref_gl_fill_ms``: the rendering reference (:mod:`app.benchmarks.reference`), measured in the
same EGL context as the frames; the context's ``GL_RENDERER`` goes to the machine description.
"""

from __future__ import annotations

import subprocess
import sys
import time
from typing import Any

import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import Pose

WINDOW_SCRIPT = """
import time
import numpy as np
from app.agent.model import build_agent
from app.agent.pose import pose_from_values
from app.render.camera import preset
from app.render.window import Window, WindowOptions

model = build_agent()
window = Window(model, WindowOptions(size=(1280, 720), vsync=False))
poses = [pose_from_values(model, {"open_jaw": 50.0 * i, "head_yaw": 0.01 * i}) for i in range(10)]
camera = preset("front")
for i in range(5):
    window.ctx.screen.use()
    window.renderer.draw(poses[i % 10], camera, aspect=16 / 9)
    window.swap()
start, frames = time.perf_counter(), 0
while frames < {frames}:
    window.ctx.screen.use()
    window.renderer.draw(poses[frames % 10], camera, aspect=16 / 9)
    window.ctx.finish()
    window.swap()
    frames += 1
print(frames / (time.perf_counter() - start))
window.close()
"""


def _laugh_poses(model: AgentModel, count: int) -> list[Pose]:
    from app.agent.pose import pose_from_values

    phases = np.linspace(0, 2 * np.pi, count, endpoint=False)
    return [
        pose_from_values(
            model,
            {
                "open_jaw": 250 + 250 * np.sin(p),
                "raise_l_cornerlip": 150.0,
                "raise_r_cornerlip": 150.0,
                "stretch_l_cornerlip": 100.0,
                "stretch_r_cornerlip": 100.0,
                "lift_l_cheek": 150.0,
                "lift_r_cheek": 150.0,
                "head_pitch": -0.1 * np.sin(p),
                "vt6.pitch": -0.03 * np.sin(p),
            },
        )
        for p in phases
    ]


def _frame_times(repeats: int) -> tuple[np.ndarray, str, list[float]]:
    """Frame times (ms), the context's GL renderer and the reference fill times (ms)."""
    from app.agent.model import build_agent
    from app.benchmarks.reference import gl_fill_times, gl_renderer
    from app.render.camera import preset
    from app.render.offscreen import OffscreenRenderer

    model = build_agent()
    renderer = OffscreenRenderer(model, (1280, 720), samples=0)
    poses = _laugh_poses(model, 16)
    camera = preset("front")
    times = []
    for i in range(repeats + 5):
        started = time.perf_counter()
        renderer.render(poses[i % len(poses)], camera)
        times.append(time.perf_counter() - started)
    name, fills = gl_renderer(renderer.ctx), gl_fill_times(renderer.ctx, max(5, repeats // 10))
    renderer.release()
    return np.array(times[5:]) * 1000.0, name, fills


def _window_fps(frames: int) -> float:
    from app.benchmarks.display import virtual_display
    from app.errors import CommandError

    try:
        with virtual_display() as display:
            result = subprocess.run(
                [sys.executable, "-c", WINDOW_SCRIPT.replace("{frames}", str(frames))],
                capture_output=True,
                text=True,
                timeout=300,
                check=False,
                env={"DISPLAY": display, "PATH": "/usr/bin:/bin"},
            )
    except CommandError:
        return float("nan")
    return float(result.stdout.split()[-1]) if result.returncode == 0 else float("nan")


def run(quick: bool) -> dict[str, Any]:
    from app.benchmarks.reference import GL_REFERENCE

    times, renderer, fills = _frame_times(30 if quick else 200)
    frames = 30 if quick else 200
    return {
        "render_frame_ms_median": float(np.median(times)),
        "render_frame_ms_p95": float(np.percentile(times, 95)),
        "window_fps_agent": _window_fps(frames),
        GL_REFERENCE: float(np.median(fills)),
        "machine": {"gl_renderer": renderer},
        "repetitions": {
            "render_frame_ms_median": len(times),
            "render_frame_ms_p95": len(times),
            "window_fps_agent": frames,
            GL_REFERENCE: len(fills),
        },
    }
