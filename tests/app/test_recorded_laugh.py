"""A recorded laugh drives the agent: its sound is the recording, the mouth follows its level."""

from __future__ import annotations

import hashlib
import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.io import wavfile

LAUGHLAB = Path(sys.executable).parent / "laughlab"


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A laugh of laughlab's male voice, dry, at 22.05 kHz in stereo (another rate and layout
    than the corpus's): a stand-in for a recording."""
    from synthesis.model import LaughRequest, Phoneme
    from synthesis.perform import perform

    labels = ["silence", "fricative", "a", "silence", "fricative", "a", "silence"]
    labels += ["fricative", "e", "silence", "ne", "silence"]
    durations = [0.3, 0.07, 0.14, 0.1, 0.06, 0.13, 0.12, 0.06, 0.12, 0.25, 0.3, 0.2]
    request = LaughRequest(tuple(map(Phoneme, labels, durations)), intensity=0.9)
    sound = perform(request, None, sample_rate=22050, seed=3, voice="male", room="none").voice()
    sound = sound / np.max(np.abs(sound)) * 0.8
    noise = np.random.default_rng(0).normal(0, 3e-4, (sound.size, 2))
    stereo = np.stack([sound, sound], axis=1) + noise
    path = tmp_path_factory.mktemp("recorded") / "laugh.wav"
    wavfile.write(path, 22050, np.round(stereo * 32767).astype(np.int16))
    return path


def _laughlab(*arguments: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), *map(str, arguments)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def _mp4_audio(path: Path) -> np.ndarray:
    import imageio_ffmpeg

    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(path)]
    command += ["-f", "f32le", "-acodec", "pcm_f32le", "-"]
    decoded = subprocess.run(command, capture_output=True, check=True).stdout
    return np.frombuffer(decoded, dtype=np.float32)


@pytest.mark.slow
def test_a_recorded_laugh_renders_with_its_own_sound_and_the_mouth_on_its_level(
    recording: Path, tmp_path: Path
) -> None:
    from app.agent.model import build_agent
    from app.agent.pose import PoseTrack
    from app.render.camera import preset
    from app.render.inputs import load_playable
    from app.render.measure import measure_track
    from synthesis.audio import read_audio
    from synthesis.prosody import prosody_from_file

    video = tmp_path / "laugh.mp4"
    result = _laughlab("render", recording, "--out", video, "--size", "160x120")
    assert result.returncode == 0, result.stderr
    samples, rate = read_audio(recording)
    heard = _mp4_audio(video)
    assert heard.size == samples.size
    np.testing.assert_array_equal(heard, samples.astype(np.float32))

    playable = load_playable(recording)
    assert playable.recorded
    assert playable.sample_rate == round(rate)
    agent = build_agent()
    measures = measure_track(agent, PoseTrack(agent, playable.animation), preset("front"))
    energy = prosody_from_file(recording)
    level = 20 * np.log10(np.maximum(energy.energy, 1e-6))
    at_frames = np.interp(measures.times, np.arange(energy.n_frames) / energy.rate, level)
    assert np.corrcoef(measures.mouth_opening, at_frames)[0, 1] > 0.5


def test_a_recorded_laugh_synthesizes_motion(recording: Path, tmp_path: Path) -> None:
    result = _laughlab("synth", recording, "--out", tmp_path / "laugh.bvh")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "laugh.bvh").stat().st_size > 0


def test_transcribe_writes_a_request_that_reads_back(recording: Path, tmp_path: Path) -> None:
    from app.cli import main
    from synthesis.io import read_request

    out = tmp_path / "laugh.TextGrid"
    assert main(["transcribe", str(recording), "--out", str(out)]) == 0
    request = read_request(out)
    assert "silence" in request.labels
    assert request.duration == pytest.approx(1.85, abs=0.02)
    assert main(["transcribe", str(recording), "--out", str(tmp_path / "x.json")]) == 0
    assert read_request(tmp_path / "x.json").prosody is not None


BAD_RECORDINGS: list[tuple[str, bytes | np.ndarray | None]] = [
    ("silent.wav", np.zeros(16000, dtype=np.int16)),
    ("empty.wav", np.zeros(0, dtype=np.int16)),
    ("noise.flac", b"fLaC\x00\x00\x00\x22" + bytes(40)),
    ("text.wav", b"ha ha ha, not a sound"),
    ("missing.wav", None),
]


@pytest.mark.parametrize(("name", "content"), BAD_RECORDINGS)
def test_bad_recordings_exit_2_with_one_line(
    tmp_path: Path,
    name: str,
    content: bytes | np.ndarray | None,
    capsys: pytest.CaptureFixture[str],
) -> None:
    from app.cli import main

    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        wavfile.write(path, 16000, content)
    for command in ("transcribe", "render", "synth"):
        out = tmp_path / {"transcribe": "o.json", "render": "o.png", "synth": "o.json"}[command]
        assert main([command, str(path), "--out", str(out)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1
        assert lines[0].startswith(f"laughlab: error: {path}")


def test_a_bad_recording_exits_2_from_the_installed_command(tmp_path: Path) -> None:
    path = tmp_path / "silent.wav"
    wavfile.write(path, 44100, np.zeros(44100, dtype=np.int16))
    result = _laughlab("transcribe", path, "--out", tmp_path / "x.TextGrid")
    assert result.returncode == 2
    assert result.stderr.strip() == (
        f"laughlab: error: {path}: the recording is silent (peak 0, below 0.0001)"
    )


@pytest.mark.slow
def test_bench_reports_the_transcription_realtime_factor() -> None:
    from app.benchmarks import BENCHMARK_MODULES
    from app.benchmarks.transcription import run

    assert "transcription" in BENCHMARK_MODULES
    figures = run(quick=True)
    # The goal is 20x on the CI machine; a loaded one may run slower, never 10 times slower.
    assert figures["transcribe_realtime_factor"] > 10


@pytest.mark.slow
def test_a_study_with_recorded_laughs_runs_through_simulate(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from app.cli import main
    from synthesis.resources import ASSETS

    english = ASSETS / "studies" / "riddles-en.toml"
    text = english.read_text(encoding="utf-8").replace('"../', f'"{english.parent.parent}/')
    for reaction in ("reaction-short.json", "reaction-long.json"):
        assert reaction in text
        text = text.replace(f"{english.parent.parent}/laughs/{reaction}", str(recording))
    config = tmp_path / "recorded.toml"
    config.write_text(text, encoding="utf-8")
    assert main(["check", str(config)]) == 0
    assert "laugh.wav (recorded, 1.85 s, sha256 " in capsys.readouterr().out
    arguments = ["simulate", "--config", str(config), "--participants", "1"]
    arguments += ["--db", str(tmp_path / "study.db"), "--cache", str(tmp_path / "cache")]
    assert main(arguments) == 0
    assert "36 answers" in capsys.readouterr().out
    digest = hashlib.sha256(recording.read_bytes()).hexdigest()
    with sqlite3.connect(tmp_path / "study.db") as database:
        played = database.execute(
            "SELECT detail FROM events WHERE what = 'PlayReaction' AND kind = 'action'"
        ).fetchall()
    laughs = [json.loads(detail) for (detail,) in played if '"laugh"' in detail]
    assert laughs
    assert all(laugh["laugh_sha256"] == digest for laugh in laughs if laugh["kind"] == "laugh")


def test_the_session_plays_a_recorded_laugh_as_it_is(recording: Path) -> None:
    from app.desktop.media import laughing
    from synthesis.audio import read_audio, resample
    from synthesis.bundle import default_model

    cue = laughing(recording, default_model(), sample_rate=48000)
    samples, rate = read_audio(recording)
    np.testing.assert_array_equal(cue.sound, resample(samples, round(rate), 48000))
    assert cue.values.shape[0] == pytest.approx(samples.size / rate * cue.fps, abs=2)
