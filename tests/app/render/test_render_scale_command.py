"""``--render-scale`` of ``laughlab play`` and ``laughlab run`` through the console script."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from synthesis.formats import write_animation
from synthesis.model import Animation, Track

LAUGHLAB = Path(sys.executable).parent / "laughlab"


def _run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), *args], capture_output=True, text=True, timeout=300, check=False, env=env
    )


def _animation_file(folder: Path) -> Path:
    values = np.linspace(0, 400, 10)[:, None]
    track = Track.from_names(25.0, ["open_jaw"], ["MNS"], values)
    path = folder / "anim.json"
    write_animation(Animation.stack(25.0, [track]), path)
    return path


@pytest.mark.parametrize(("command", "value"), [("play", "0.1"), ("play", "1.5"), ("run", "-1")])
def test_a_render_scale_out_of_range_is_one_line(tmp_path: Path, command: str, value: str) -> None:
    args = (
        [str(_animation_file(tmp_path))]
        if command == "play"
        else ["--config", str(tmp_path / "study.toml"), "--participant", "P01"]
    )
    result = _run(command, *args, "--render-scale", value)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0] == (
        f"laughlab: error: --render-scale={float(value)} must be between 0.25 and 1.0"
        " (1.0: full resolution)"
    )


def test_play_at_a_fixed_render_scale(display: str, tmp_path: Path) -> None:
    env = dict(os.environ, DISPLAY=display)
    args = ["--mute", "--size", "320x180", "--render-scale", "0.7"]
    result = _run("play", str(_animation_file(tmp_path)), *args, env=env)
    assert result.returncode == 0, result.stderr
    assert "played 0.40 s" in result.stdout
