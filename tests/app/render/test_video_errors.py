"""A failing ffmpeg is one line of laughlab's, with ffmpeg's reason and not its command line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from synthesis.resources import ASSETS

LAUGHLAB = str(Path(sys.executable).parent / "laughlab")


def test_an_ffmpeg_failure_is_one_line_with_its_reason(tmp_path: Path) -> None:
    # A stand-in for an ffmpeg that fails (a full disk, a broken build): it says why and exits 1.
    failing = tmp_path / "ffmpeg"
    failing.write_text("#!/bin/sh\necho 'Conversion failed! (disk full)' >&2\nexit 1\n")
    failing.chmod(0o755)
    out = tmp_path / "laugh.mp4"
    laugh = ASSETS / "laughs" / "reaction-short.json"
    done = subprocess.run(
        [LAUGHLAB, "render", str(laugh), "--out", str(out), "--size", "64x64"],
        check=False,
        capture_output=True,
        text=True,
        env={**os.environ, "IMAGEIO_FFMPEG_EXE": str(failing)},
        timeout=300,
    )
    assert done.returncode == 2
    lines = [line for line in done.stderr.replace("\r", "\n").splitlines() if line.strip()]
    errors = [line for line in lines if "laughlab: error:" in line]
    assert len(errors) == 1, done.stderr
    assert "ffmpeg could not write the video (Conversion failed! (disk full))" in errors[0]
    assert "FFMPEG COMMAND" not in done.stderr
    # ffmpeg's own message reached laughlab's line only, not the terminal on its own.
    assert sum("Conversion failed" in line for line in lines) == 1


def test_an_animation_with_absurd_rate_or_values_is_refused(tmp_path: Path) -> None:
    import json

    laugh = tmp_path / "laugh.json"
    subprocess.run(
        [LAUGHLAB, "synth", str(ASSETS / "laughs" / "reaction-short.json"), "--out", str(laugh)],
        check=True,
        capture_output=True,
    )
    animation = json.loads(laugh.read_text())
    slow, loud = dict(animation, fps=1e-9), json.loads(laugh.read_text())
    loud["values"][0][0] = 1e308
    for name, content, expected in (
        ("slow.json", slow, "fps=1e-09 must be in 1..1000"),
        ("loud.json", loud, "values must stay within ±100000; 1e+308 at frame 0"),
    ):
        path = tmp_path / name
        path.write_text(json.dumps(content))
        done = subprocess.run(
            [LAUGHLAB, "render", str(path), "--out", str(tmp_path / "x.png"), "--size", "64x64"],
            check=False,
            capture_output=True,
            text=True,
        )
        assert done.returncode == 2
        assert done.stderr.count("\n") == 1
        assert expected in done.stderr
        assert not (tmp_path / "x.png").exists()
