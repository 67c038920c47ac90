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
