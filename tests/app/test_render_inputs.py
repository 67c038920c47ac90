"""``laughlab render`` refuses at once what would hang or fail after rendering (issue 15 case 14):
a pipe as input, ``--out`` in a missing folder or naming a folder. One line, exit status 2."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

LAUGHLAB = Path(sys.executable).parent / "laughlab"
LAUGH = Path(__file__).parents[1] / "fixtures" / "requests" / "laugh.json"


def render(*args: object) -> str:
    result = subprocess.run(
        [str(LAUGHLAB), "render", *map(str, args)],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert "FFMPEG COMMAND" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("laughlab: error: ")
    return lines[0]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")
def test_case14_a_pipe_as_input_is_refused_without_waiting(tmp_path: Path) -> None:
    pipe = tmp_path / "laugh.json"
    os.mkfifo(pipe)
    assert "not a file or a folder" in render(pipe, "--out", tmp_path / "x.png")


def test_case14_out_in_a_missing_folder_is_refused_before_ffmpeg(tmp_path: Path) -> None:
    line = render(LAUGH, "--out", tmp_path / "absent" / "laugh.mp4")
    assert "no such folder" in line
    (tmp_path / "laugh.mp4").mkdir()
    assert "is a folder" in render(LAUGH, "--out", tmp_path / "laugh.mp4")
