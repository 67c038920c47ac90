"""Requests are bounded by what a laugh can be, and refused at once in one line beyond that."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from synthesis import LaughRequest, Phoneme, SynthesisError
from synthesis.model import MAX_PHONEMES, MAX_REQUEST_SECONDS

LAUGHLAB = str(Path(sys.executable).parent / "laughlab")


def test_too_many_phonemes_are_refused_before_synthesis(tmp_path: Path) -> None:
    laugh = tmp_path / "many.json"
    phonemes = [{"label": "a", "duration": 0.0005}] * (MAX_PHONEMES + 1)
    laugh.write_text(json.dumps({"phonemes": phonemes}))
    done = subprocess.run(
        [LAUGHLAB, "synth", str(laugh), "--out", str(tmp_path / "x.npz")],
        check=False,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert f"{MAX_PHONEMES + 1} pseudo-phonemes" in done.stderr
    assert not (tmp_path / "x.npz").exists()


def test_intervals_beyond_the_limit_are_refused() -> None:
    step = 0.01
    intervals = ((i * step, (i + 1) * step, "a") for i in range(MAX_PHONEMES + 10))
    with pytest.raises(SynthesisError, match="more than a laugh request may hold"):
        LaughRequest.from_intervals(intervals)
    at_the_limit = [(i * step, (i + 1) * step, "a") for i in range(MAX_PHONEMES)]
    assert len(LaughRequest.from_intervals(at_the_limit).phonemes) == MAX_PHONEMES


def test_a_huge_duration_is_one_short_line() -> None:
    with pytest.raises(SynthesisError) as caught:
        Phoneme("a", 1e308)
    assert len(str(caught.value)) < 120
    assert "1e+308" in str(caught.value)
    with pytest.raises(SynthesisError, match="longer than 600 s"):
        LaughRequest(tuple(Phoneme("a", 300.0) for _ in range(3)))
    assert MAX_REQUEST_SECONDS == 600.0


@pytest.mark.parametrize(
    ("command", "out"),
    [("laugh-audio", "x.wav"), ("synth", "x.json"), ("render", "x.png")],
)
def test_a_negative_seed_is_one_line(tmp_path: Path, command: str, out: str) -> None:
    laugh = tmp_path / "laugh.json"
    laugh.write_text(json.dumps({"phonemes": [{"label": "a", "duration": 0.3}]}))
    done = subprocess.run(
        [LAUGHLAB, command, str(laugh), "--out", str(tmp_path / out), "--seed", "-1"],
        check=False,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert done.stderr == "laughlab: error: seed=-1 must be a non-negative integer\n"
