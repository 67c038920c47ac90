"""The glfw window under a private Xvfb: its pixels match the offscreen render.

Mesa cannot make a GLX context current in a process that already made an EGL one, so the
window runs in its own process (as ``laughlab play`` does) and hands its screenshot back.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import PoseTrack
from app.render.camera import preset
from app.render.offscreen import OffscreenRenderer
from synthesis.formats import write_animation
from synthesis.model import Animation, Track

WINDOW_SCRIPT = """
import sys
import numpy as np
from app.agent.model import build_agent
from app.agent.pose import PoseTrack
from app.render.camera import preset
from app.render.clock import SteppedClock
from synthesis.formats import read_animation
from app.render.window import Window, WindowOptions, play
from pathlib import Path

model = build_agent()
track = PoseTrack(model, read_animation(Path(sys.argv[1])))
window = Window(model, WindowOptions(size=(320, 180), vsync=False))
shots = []
grab = lambda frame, seconds: shots.append(window.screenshot()) if frame == 3 else None
drawn = play(window, track, SteppedClock(1 / 25), preset("front"), linger=0.0, on_frame=grab)
window.close()
np.save(sys.argv[2], shots[0])
print(drawn)
"""


def _animation(rng: np.random.Generator) -> Animation:
    jaw = 250 + 250 * np.sin(np.linspace(0, 6, 12))
    values = np.stack([jaw, rng.normal(0, 0.02, 12)], axis=1)
    track = Track.from_names(25.0, ["open_jaw", "head_yaw"], ["MNS", "rad"], values)
    return Animation.stack(25.0, [track])


def test_window_screenshot_matches_offscreen(
    display: str,
    model: AgentModel,
    offscreen: OffscreenRenderer,
    rng: np.random.Generator,
    tmp_path: Path,
) -> None:
    animation = _animation(rng)
    write_animation(animation, tmp_path / "anim.npz")
    result = subprocess.run(
        [
            sys.executable,
            "-c",
            WINDOW_SCRIPT,
            str(tmp_path / "anim.npz"),
            str(tmp_path / "shot.npy"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert int(result.stdout.split()[-1]) >= animation.n_frames
    shot = np.load(tmp_path / "shot.npy")
    expected = offscreen.render(PoseTrack(model, animation).pose(3), preset("front"))
    difference = np.abs(shot.astype(int) - expected.astype(int))
    assert difference.mean() < 1.0
    assert (difference.max(axis=2) > 24).mean() < 0.002
