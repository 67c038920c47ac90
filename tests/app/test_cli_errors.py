"""The installed ``laughlab`` command on bad laugh requests: exit 2, one line, no traceback."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.io import wavfile

LAUGHLAB = Path(sys.executable).parent / "laughlab"
FIXTURES = Path(__file__).parents[1] / "fixtures" / "requests"
A = {"label": "a", "duration": 0.2}


def _laugh_audio(*arguments: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), "laugh-audio", *map(str, arguments)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def _greta(folder: Path, indices: str, durations: str) -> Path:
    folder.mkdir()
    (folder / "phoSeqIndex0.txt").write_text(indices)
    (folder / "durSeq0.txt").write_text(durations)
    return folder


BAD: list[tuple[str, str | bytes]] = [
    ("empty.json", ""),
    ("garbage.lab", b"\x7fELF\x02\x01\x01\x00\x00\x00\xff\xfe"),
    ("truncated.TextGrid", (FIXTURES / "laugh.TextGrid").read_text()[:300]),
    ("label.lab", "0 1000000 giggle\n"),
    ("overlap.lab", "0 2000000 a\n1000000 3000000 e\n"),
    ("zero.json", json.dumps({"phonemes": [{"label": "a", "duration": 0}]})),
    ("types.json", json.dumps({"phonemes": [{"label": "a", "duration": "long"}]})),
    ("toolong.json", json.dumps({"phonemes": [{"label": "a", "duration": 900}]})),
    (
        "nan.json",
        '{"phonemes": [{"label": "a", "duration": 0.2}], '
        '"prosody": {"rate": 100, "pitch": [NaN], "energy": [0]}}',
    ),
    (
        "coverage.json",
        json.dumps(
            {"phonemes": [A], "prosody": {"rate": 100, "pitch": [0] * 90, "energy": [0] * 90}}
        ),
    ),
    ("binary.TextGrid", b"ooBinaryFile\x08TextGrid\x00\x00\x00\x00\x00\x00"),
]


@pytest.mark.parametrize(("name", "content"), BAD, ids=[name for name, _ in BAD])
def test_bad_request_file(tmp_path: Path, name: str, content: str | bytes) -> None:
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    _assert_one_line_error(_laugh_audio(path, "--out", tmp_path / "x.wav"), name)
    assert not (tmp_path / "x.wav").exists()


@pytest.mark.parametrize(
    ("indices", "durations", "fragment"),
    [
        ("12 15", "3 2", "15"),
        ("12 1", "3", "phoSeqIndex0.txt"),
        ("12", "-1", "(-1)"),
        ("12", "0", "every duration is 0 frames"),
    ],
)
def test_bad_greta_folder(tmp_path: Path, indices: str, durations: str, fragment: str) -> None:
    folder = _greta(tmp_path / "greta_laugh", indices, durations)
    result = _laugh_audio(folder, "--out", tmp_path / "x.wav")
    _assert_one_line_error(result, "greta_laugh")
    assert fragment in result.stderr


def test_missing_files(tmp_path: Path) -> None:
    _assert_one_line_error(_laugh_audio(tmp_path / "nope.json", "--out", "x.wav"), "nope.json")
    result = _laugh_audio(FIXTURES / "laugh.lab", "--out", "x.wav", "--wav", tmp_path / "no.wav")
    _assert_one_line_error(result, "no.wav")
    _assert_one_line_error(_laugh_audio(_greta(tmp_path / "g", "12", ""), "--out", "x.wav"), "g")


def test_recording_too_short_for_the_request(tmp_path: Path) -> None:
    wav = tmp_path / "short.wav"
    wavfile.write(wav, 16000, np.zeros(1600, dtype=np.int16))
    result = _laugh_audio(FIXTURES / "laugh.lab", "--out", tmp_path / "x.wav", "--wav", wav)
    _assert_one_line_error(result, "laugh.lab")
    assert "short.wav" in result.stderr


def _assert_one_line_error(result: subprocess.CompletedProcess[str], name: str) -> None:
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("laughlab: error: ")
    assert name in lines[0]


def _has_voice() -> bool:
    if importlib.util.find_spec("synthesis.voice") is None:
        return False
    import synthesis.voice

    return hasattr(synthesis.voice, "synthesize_laugh")


@pytest.mark.skipif(not _has_voice(), reason="the laughter voice is not built yet")
@pytest.mark.parametrize("name", ["laugh.json", "laugh.lab", "laugh.TextGrid", "greta"])
def test_good_request_makes_a_sound(tmp_path: Path, name: str) -> None:
    out = tmp_path / "laugh.wav"
    result = _laugh_audio(FIXTURES / name, "--out", out)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    rate, samples = wavfile.read(out)
    assert samples.size == pytest.approx(0.76 * rate, abs=0.05 * rate)


@pytest.mark.skipif(not _has_voice(), reason="the laughter voice is not built yet")
def test_padded_prosody_warns_on_one_line(tmp_path: Path) -> None:
    wav = tmp_path / "rec.wav"
    t = np.arange(8000) / 16000
    wavfile.write(wav, 16000, np.round(8000 * np.sin(2 * np.pi * 250 * t)).astype(np.int16))
    result = _laugh_audio(FIXTURES / "laugh.lab", "--out", tmp_path / "x.wav", "--wav", wav)
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("laughlab: warning: ")
    assert "padded" in lines[0]
