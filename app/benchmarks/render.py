"""Rendering benchmarks: the full agent per frame offscreen (EGL) and in a window (Xvfb).

``render_frame_ms_median`` / ``render_frame_ms_p95``: one laughing frame at 1280×720 with a
different pose each time (FAP values and joint matrices uploaded), drawn and read back, without
MSAA (what the window runs). ``window_fps_agent``: frames per second of the window's main loop under
a private Xvfb at the adaptive render scale (``window_agent_render_scale`` the scale it settled
on), ``window_fps_agent_full`` at scale 1.0, measured in turns with it
(:mod:`app.benchmarks.scale_ab`) in a child process (a GLX window cannot share a process with
EGL).
``ref_gl_fill_ms``: the rendering reference (:mod:`app.benchmarks.reference`), measured in the
same EGL context as the frames; the context's ``GL_RENDERER`` goes to the machine description.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from typing import Any

import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import Pose


def _window_agent(frames: int) -> dict[str, float]:
    """The agent alone in a 1280×720 window (no screens), adaptive scale and 1.0 in turns."""
    from app.agent.model import build_agent
    from app.agent.pose import pose_from_values
    from app.benchmarks.scale_ab import ScaleComparison, compare_scales
    from app.render.camera import preset
    from app.render.window import Window, WindowOptions

    model = build_agent()
    window = Window(model, WindowOptions(size=(1280, 720), vsync=False))
    poses = [
        pose_from_values(model, {"open_jaw": 50.0 * i, "head_yaw": 0.01 * i}) for i in range(10)
    ]
    camera, drawn = preset("front"), [0]

    def step() -> None:
        window.draw_pose(poses[drawn[0] % 10], camera, time.perf_counter())
        window.ctx.finish()
        window.swap()
        drawn[0] += 1

    try:
        measured = compare_scales(window, step, frames)
    finally:
        window.close()
    return {
        "window_fps_agent": ScaleComparison.fps(measured.adaptive),
        "window_fps_agent_full": ScaleComparison.fps(measured.full),
        "window_agent_render_scale": measured.scale,
    }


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


def _window_fps(frames: int) -> dict[str, float]:
    from app.benchmarks.display import virtual_display
    from app.errors import CommandError

    code = (
        "import json; from app.benchmarks.render import _window_agent;"
        f" print(json.dumps(_window_agent({int(frames)})))"
    )
    try:
        with virtual_display() as display:
            result = subprocess.run(
                [sys.executable, "-c", code],
                capture_output=True,
                text=True,
                timeout=300,
                check=False,
                env={"DISPLAY": display, "PATH": "/usr/bin:/bin"},
            )
    except CommandError:
        return {}
    if result.returncode != 0:
        return {}
    return {key: float(value) for key, value in json.loads(result.stdout.splitlines()[-1]).items()}


def run(quick: bool) -> dict[str, Any]:
    from app.benchmarks.reference import GL_REFERENCE
    from app.benchmarks.scale_ab import BLOCKS

    times, renderer, fills = _frame_times(30 if quick else 200)
    frames = 60 if quick else 300
    window = _window_fps(frames)
    return {
        "render_frame_ms_median": float(np.median(times)),
        "render_frame_ms_p95": float(np.percentile(times, 95)),
        **window,
        GL_REFERENCE: float(np.median(fills)),
        "machine": {"gl_renderer": renderer},
        "repetitions": {
            "render_frame_ms_median": len(times),
            "render_frame_ms_p95": len(times),
            **{key: BLOCKS * max(2, frames // BLOCKS) for key in window if "fps" in key},
            GL_REFERENCE: len(fills),
        },
    }
