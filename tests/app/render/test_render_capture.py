"""A Live Link Face capture on the agent: ``render``, ``play`` and ``synth`` of the shipped
capture (a laugh laughlab exported as Live Link Face CSV) and, where ``../shared`` has it, of a
real iPhone recording."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from synthesis.formats import read_animation
from synthesis.resources import ASSETS

LAUGHLAB = Path(sys.executable).parent / "laughlab"
CAPTURE = ASSETS / "captures" / "laugh-capture.csv"
RECORDING = (
    Path(__file__).resolve().parents[3].parent
    / "shared"
    / "real-formats"
    / "livelink"
    / "MySlate_3_Jason_Millers_iPhone.csv"
)


def _run(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), *args], capture_output=True, text=True, timeout=300, check=False, env=env
    )


def test_shipped_capture_is_a_live_link_face_export_of_a_laugh() -> None:
    header = CAPTURE.read_text().split("\n", 2)[:2]
    assert header[0].startswith("Timecode,BlendShapeCount,EyeBlinkLeft,")
    assert header[1].startswith("00:00:00:00.000,61,")
    animation = read_animation(CAPTURE)
    assert animation.fps == 60.0
    assert animation.column("open_jaw").max() > 100  # the laugh opens the mouth


@pytest.mark.parametrize(
    ("path", "frames"),
    [(CAPTURE, 174), pytest.param(RECORDING, 328, id="real-recording")],
    ids=["shipped", "real-recording"],
)
def test_render_a_capture(tmp_path: Path, path: Path, frames: int) -> None:
    if not path.exists():
        pytest.skip(f"no {path}")
    out = tmp_path / "sheet.png"
    result = _run("render", str(path), "--out", str(out), "--size", "160x90", "--samples", "0")
    assert result.returncode == 0, result.stderr
    assert f"({frames} frames at 60 fps, 160x90)" in result.stdout
    with Image.open(out) as image:
        assert image.size == (4 * 160 + 5 * 4, 2 * 90 + 3 * 4)


def test_synth_converts_a_capture(tmp_path: Path) -> None:
    bvh, fap = tmp_path / "laugh.bvh", tmp_path / "laugh.fap"
    for out in (bvh, fap):
        result = _run("synth", str(CAPTURE), "--out", str(out))
        assert result.returncode == 0, result.stderr
    assert "Frames: 174\nFrame Time: 0.01666666667\n" in bvh.read_text()
    assert fap.read_text().startswith("2.1 laughlab 25 73\n")  # 2.9 s at Greta's 25 fps


def test_play_a_capture_in_a_window(display: str) -> None:
    env = dict(os.environ, DISPLAY=display)
    result = _run("play", str(CAPTURE), "--mute", "--size", "320x180", env=env)
    assert result.returncode == 0, result.stderr
    assert "played 2.90 s" in result.stdout
