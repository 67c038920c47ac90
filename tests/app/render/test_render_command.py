"""``laughlab render`` and ``laughlab play`` through the real console script."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import moderngl
import numpy as np
import pytest
from PIL import Image

from app.agent.model import AgentModel
from app.agent.pose import PoseTrack
from app.render.camera import preset
from app.render.offscreen import OffscreenRenderer
from app.render.video import probe
from synthesis.formats import read_animation, write_animation
from synthesis.model import Animation, Track
from synthesis.resources import ASSETS

LAUGHLAB = Path(sys.executable).parent / "laughlab"


def _run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), *args], capture_output=True, text=True, timeout=300, check=False, env=env
    )


def _animation_file(folder: Path, rng: np.random.Generator) -> Path:
    values = np.stack([np.linspace(0, 400, 10), rng.normal(0, 50, 10)], axis=1)
    track = Track.from_names(25.0, ["open_jaw", "raise_l_cornerlip"], ["MNS", "MNS"], values)
    path = folder / "anim.json"
    write_animation(Animation.stack(25.0, [track]), path)
    return path


def test_render_png_contact_sheet(
    tmp_path: Path, rng: np.random.Generator, model: AgentModel, gl_context: moderngl.Context
) -> None:
    """Eight frames spread over the animation, each the agent's pose at that frame."""
    out = tmp_path / "sheet.png"
    source = _animation_file(tmp_path, rng)
    result = _run("render", str(source), "--out", str(out), "--size", "160x90")
    assert result.returncode == 0, result.stderr
    with Image.open(out) as image:
        assert image.size == (4 * 160 + 5 * 4, 2 * 90 + 3 * 4)
        sheet = np.asarray(image.convert("RGB")).astype(int)
    track = PoseTrack(model, read_animation(source))
    renderer = OffscreenRenderer(model, (160, 90), samples=4, ctx=gl_context)
    try:
        for index, frame in enumerate(np.linspace(0, track.n_frames - 1, 8).round().astype(int)):
            row, column = divmod(index, 4)
            top, left = 4 + row * (90 + 4), 4 + column * (160 + 4)
            tile = sheet[top : top + 90, left : left + 160]
            expected = renderer.render(track.pose(int(frame)), preset("front")).astype(int)
            assert np.abs(tile - expected).mean() < 1.0, f"tile {index} is not frame {frame}"
    finally:
        renderer.release()
    first, last = sheet[4 : 4 + 90, 4 : 4 + 160], sheet[98 : 98 + 90, 496 : 496 + 160]
    assert np.abs(first - last).mean() > 0.1  # the jaw has opened (a small face at 160x90)


def test_render_mp4_has_video_and_audio_of_the_laugh(tmp_path: Path) -> None:
    out = tmp_path / "laugh.mp4"
    request = ASSETS / "laughs" / "demo-laugh.json"
    result = _run("render", str(request), "--out", str(out), "--size", "160x90", "--samples", "0")
    assert result.returncode == 0, result.stderr
    report = probe(out)
    assert re.search(r"Stream #0:\d.*Video: h264.*160x90.*25 fps", report)
    assert re.search(r"Stream #0:\d.*Audio: aac.*44100 Hz", report)
    hours, minutes, seconds = re.search(r"Duration: (\d+):(\d+):([\d.]+)", report).groups()  # type: ignore[union-attr]
    duration = int(hours) * 3600 + int(minutes) * 60 + float(seconds)
    from synthesis.io import read_request

    assert duration == pytest.approx(read_request(request).duration, abs=0.1)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--out", "x.gif"], "--out must end in .mp4 or .png"),
        (["--out", "x.png", "--size", "big"], "--size must be WIDTHxHEIGHT"),
        (["--out", "x.mp4", "--size", "161x90"], "even width and height"),
    ],
)
def test_render_rejects_bad_options(
    tmp_path: Path, rng: np.random.Generator, args: list[str], message: str
) -> None:
    args = [str(tmp_path / a) if a.startswith("x.") else a for a in args]
    result = _run("render", str(_animation_file(tmp_path, rng)), *args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("laughlab: error:")
    assert message in lines[0]


def test_render_missing_input_is_one_line(tmp_path: Path) -> None:
    result = _run("render", str(tmp_path / "nope.npz"), "--out", str(tmp_path / "x.png"))
    assert result.returncode == 2
    assert result.stderr.startswith("laughlab: error:")
    assert "nope.npz" in result.stderr


def test_play_runs_in_a_window(display: str, tmp_path: Path, rng: np.random.Generator) -> None:
    import os

    env = dict(os.environ, DISPLAY=display)
    result = _run(
        "play", str(_animation_file(tmp_path, rng)), "--mute", "--size", "320x180", env=env
    )
    assert result.returncode == 0, result.stderr
    assert "played 0.40 s" in result.stdout
