"""The realizer: one laugh request → the full animation; and its live (streamed) form."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from synthesis import Animation, LaughRequest, Phoneme, SynthesisError
from synthesis.bundle import LaughModel, default_model
from synthesis.faps import EYEBROW_CHANNELS, HEAD_CHANNELS, LIP_JAW_CHANNELS, body_channels
from synthesis.formats import read_animation
from synthesis.io import read_request
from synthesis.realize import SelectionMethod, realize, realize_with_report
from synthesis.resources import ASSETS
from synthesis.stream import LaughStream
from synthesis.voice import with_prosody

LAUGHLAB = str(Path(sys.executable).parent / "laughlab")
DEMO = ASSETS / "laughs" / "demo-laugh.json"


@pytest.fixture(scope="module")
def model() -> LaughModel:
    return default_model()


@pytest.fixture(scope="module")
def laugh() -> LaughRequest:
    return with_prosody(read_request(DEMO))


@pytest.mark.parametrize("fps", [10.0, 25.0, 60.0, 120.0])
def test_every_channel_is_finite_with_the_right_frame_count(
    model: LaughModel, laugh: LaughRequest, fps: float
) -> None:
    animation = realize(laugh, model, fps=fps)
    assert animation.n_frames == round(laugh.duration * fps)
    assert np.isfinite(animation.values).all()
    for name in (*LIP_JAW_CHANNELS, *EYEBROW_CHANNELS, *HEAD_CHANNELS, *body_channels()):
        assert name in animation.names
    for name in ("lift_l_cheek", "close_b_l_eyelid", "close_t_l_eyelid"):
        assert name in animation.names


def test_the_jaw_opens_on_calls_and_the_face_laughs(model: LaughModel, laugh: LaughRequest) -> None:
    animation = realize(laugh, model, fps=100.0)
    times = np.arange(animation.n_frames) / 100.0
    bounds = laugh.boundaries
    labels = np.array(laugh.labels)[np.searchsorted(bounds, times, side="right") - 1]
    jaw = animation.column("open_jaw")
    assert jaw[labels == "a"].mean() > jaw[labels == "silence"].mean() + 50
    cheek = animation.column("lift_l_cheek")
    assert cheek[animation.n_frames // 2] > 100  # Duchenne cheek raise mid-laugh
    assert cheek[0] < 20


def test_intensity_brings_the_frown_and_closes_the_eyes(
    model: LaughModel, laugh: LaughRequest
) -> None:
    def at(intensity: float) -> Animation:
        request = LaughRequest(laugh.phonemes, prosody=laugh.prosody, intensity=intensity)
        return realize(request, model, idle=False)

    mild, strong = at(0.3), at(1.0)
    middle = mild.n_frames // 2
    assert strong.column("close_t_l_eyelid")[middle] > mild.column("close_t_l_eyelid")[middle] + 200
    assert strong.column("squeeze_l_eyebrow")[middle] > mild.column("squeeze_l_eyebrow")[middle]
    assert strong.column("lift_l_cheek")[middle] > 2 * mild.column("lift_l_cheek")[middle]


def test_torso_follows_the_head_never_against_it(model: LaughModel, laugh: LaughRequest) -> None:
    animation = realize(laugh, model, fps=50.0, idle=False)
    head = animation.column("head_pitch")
    torso = animation.column("vt3.pitch")
    assert np.corrcoef(head, torso)[0, 1] > 0.5


def test_viterbi_cost_is_at_most_greedy(model: LaughModel, laugh: LaughRequest) -> None:
    _, exact = realize_with_report(laugh, model, selection="viterbi")
    _, greedy = realize_with_report(laugh, model, selection="greedy")
    assert exact.cost <= greedy.cost + 1e-9
    assert exact.frames == greedy.frames


def test_mlpg_smoother_gives_a_smooth_close_trajectory(
    model: LaughModel, laugh: LaughRequest
) -> None:
    plain = realize(laugh, model, fps=100.0, idle=False, smoother="boundary").column("open_jaw")
    smooth = realize(laugh, model, fps=100.0, idle=False, smoother="mlpg").column("open_jaw")
    assert np.abs(np.diff(smooth, 2)).mean() < np.abs(np.diff(plain, 2)).mean()
    assert np.sqrt(np.mean((smooth - plain) ** 2)) < 0.25 * plain.std()


@pytest.mark.parametrize(("fps", "selection"), [(25.0, "viterbi"), (60.0, "greedy")])
def test_stream_matches_the_offline_animation(
    model: LaughModel, laugh: LaughRequest, fps: float, selection: SelectionMethod
) -> None:
    offline = realize(laugh, model, fps=fps, seed=4, selection=selection)
    stream = LaughStream(laugh, model, fps=fps, seed=4, selection=selection)
    assert stream.names == offline.names
    rows = [stream.next_frame() for _ in range(10)]
    rows.extend(stream.frames_until(1e9))
    assert stream.done
    np.testing.assert_allclose(np.array(rows), offline.values, atol=1e-9)
    with pytest.raises(SynthesisError, match="only"):
        stream.next_frame()


def test_frames_until_follows_the_clock(model: LaughModel, laugh: LaughRequest) -> None:
    stream = LaughStream(laugh, model, fps=25.0)
    assert stream.frames_until(0.0).shape[0] == 1
    assert stream.frames_until(0.5).shape[0] == 12  # frames 1..12 (t = 0.04 .. 0.48)
    assert stream.frames_until(0.5).shape[0] == 0


def test_a_one_phoneme_request_and_an_unseen_class_work(model: LaughModel) -> None:
    for label in ("vowel", "silence", "glotstop"):
        animation = realize(LaughRequest((Phoneme(label, 0.5),), intensity=0.5), model)
        assert animation.n_frames == 12
        assert np.isfinite(animation.values).all()


def test_bad_options_are_refused(model: LaughModel, laugh: LaughRequest) -> None:
    with pytest.raises(SynthesisError, match="selection='best'"):
        realize(laugh, model, selection="best")  # type: ignore[arg-type]
    with pytest.raises(SynthesisError, match="fps=0"):
        realize(laugh, model, fps=0.0)


@pytest.mark.parametrize("suffix", [".json", ".npz", ".fap", ".bap", ".bvh", ".csv"])
def test_synth_command_writes_every_format(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"laugh{suffix}"
    done = subprocess.run(
        [LAUGHLAB, "synth", str(DEMO), "--out", str(out), "--report"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["selection"] == "viterbi"
    assert report["frames"] == 73
    assert report["cost"] >= 0
    assert report["synth_ms"] > 0
    # The file holds this laugh: read back (bvhio for .bvh), its channels follow the realizer's.
    expected = realize(with_prosody(read_request(DEMO)), default_model(), fps=25.0)
    if suffix == ".bvh":
        import bvhio

        root = bvhio.readAsHierarchy(str(out))
        assert len(root.Keyframes) == expected.n_frames
        return
    written = read_animation(out)
    assert abs(written.duration - expected.duration) < 0.05
    shared = [n for n in ("open_jaw", "head_pitch", "vt6.pitch") if n in written.names]
    assert shared, written.names[:10]
    for name in shared:
        mine = np.interp(
            np.arange(written.n_frames) / written.fps,
            np.arange(expected.n_frames) / expected.fps,
            expected.column(name),
        )
        assert np.corrcoef(written.column(name), mine)[0, 1] > 0.95, name


@pytest.mark.parametrize(
    "args",
    [
        ["--out", "x.mp3"],
        ["--out", "x.json", "--fps", "0"],
        ["--out", "x.json", "--model", "missing.npz"],
    ],
)
def test_synth_bad_options_are_one_line(tmp_path: Path, args: list[str]) -> None:
    done = subprocess.run(
        [LAUGHLAB, "synth", str(DEMO), *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=False,
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("laughlab: error: ")


@pytest.mark.parametrize("duration", [0.04, 0.1, 0.14])
def test_laughs_shorter_than_the_face_envelope_kernel_work(
    model: LaughModel, duration: float, tmp_path: Path
) -> None:
    request = LaughRequest((Phoneme("a", duration),), intensity=0.8)
    animation = realize(request, model, fps=25.0)
    assert animation.n_frames == round(duration * 25.0)
    assert np.isfinite(animation.values).all()
    laugh = tmp_path / "short.json"
    laugh.write_text(json.dumps({"phonemes": [{"label": "a", "duration": duration}]}))
    out = tmp_path / "short.npz"
    done = subprocess.run(
        [LAUGHLAB, "synth", str(laugh), "--out", str(out)],
        check=False,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
