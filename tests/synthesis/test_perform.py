"""One perform step: the lips and the voice of a laugh follow one contour, for any seed."""

from __future__ import annotations

import subprocess
import sys
import wave
from pathlib import Path

import numpy as np
import pytest

from synthesis import LaughRequest, Phoneme, SynthesisError
from synthesis.bundle import LaughModel, default_model
from synthesis.formats import read_animation
from synthesis.io import read_request
from synthesis.perform import perform
from synthesis.realize import realize
from synthesis.resources import ASSETS
from synthesis.voice import natural_prosody, synthesize_laugh, with_prosody

LAUGHLAB = str(Path(sys.executable).parent / "laughlab")
DEMO = ASSETS / "laughs" / "demo-laugh.json"
FPS = 100.0
RATE = 16000


@pytest.fixture(scope="module")
def model() -> LaughModel:
    return default_model()


@pytest.fixture(scope="module")
def laugh() -> LaughRequest:
    request = read_request(DEMO)
    assert request.prosody is None  # the shipped laugh lets the voice's contour drive
    return request


def _log_energy(sound: np.ndarray, n_frames: int) -> np.ndarray:
    """Log RMS of the sound per motion frame (frame i covers [i, i + 1) / FPS)."""
    hop = round(RATE / FPS)
    padded = np.zeros(n_frames * hop)
    padded[: min(sound.size, padded.size)] = sound[: padded.size]
    rms = np.sqrt(np.mean(padded.reshape(n_frames, hop) ** 2, axis=1))
    return np.log(rms + 1e-4)


@pytest.mark.parametrize("seed", [0, 3, 17])
def test_the_jaw_opens_with_the_voice_energy(
    model: LaughModel, laugh: LaughRequest, seed: int
) -> None:
    # The dry voice: a room's tail rings on after the mouth has closed, as any room does.
    performed = perform(laugh, model, fps=FPS, sample_rate=RATE, seed=seed, idle=False, room="none")
    jaw = performed.motion().column("open_jaw")
    energy = _log_energy(performed.voice(), jaw.size)
    assert np.corrcoef(jaw, energy)[0, 1] > 0.7
    # The jaw is open where the sound is loud and nearly closed where it is silent.
    loud = energy > np.quantile(energy, 0.75)
    quiet = energy <= np.quantile(energy, 0.25)
    assert jaw[loud].mean() > jaw[quiet].mean() + 0.5 * jaw.std()


@pytest.mark.parametrize("seed", [0, 3, 17])
def test_lips_and_voice_use_the_contour_of_the_same_seed(
    model: LaughModel, laugh: LaughRequest, seed: int
) -> None:
    contour = natural_prosody(laugh.phonemes, intensity=laugh.intensity, seed=seed)
    performed = perform(laugh, model, fps=FPS, sample_rate=RATE, seed=seed, idle=False)
    assert performed.request.prosody is not None
    np.testing.assert_array_equal(performed.request.prosody.pitch, contour.pitch)
    np.testing.assert_array_equal(performed.request.prosody.energy, contour.energy)
    # The realizer alone, given the seed, moves the lips on that seed's contour...
    # (the lower lip's middle: only the lip/jaw model moves it; the Duchenne display holds
    # the jaw open between calls)
    lips = realize(laugh, model, fps=FPS, seed=seed, idle=False).column("raise_b_midlip")
    voiced = LaughRequest(laugh.phonemes, prosody=contour, intensity=laugh.intensity)
    expected = model.lipjaw.predict(voiced, fps=FPS).column("raise_b_midlip")
    np.testing.assert_allclose(lips, expected, atol=1e-9)
    # ...and the voice alone, given the seed, renders the same contour.
    np.testing.assert_array_equal(
        synthesize_laugh(laugh, sample_rate=RATE, seed=seed).astype(np.float32),
        performed.sound,
    )


def test_the_seed_changes_the_contour_the_lips_follow(
    model: LaughModel, laugh: LaughRequest
) -> None:
    jaws = [realize(laugh, model, fps=FPS, seed=s, idle=False).column("open_jaw") for s in (0, 3)]
    assert np.abs(jaws[0] - jaws[1]).max() > 1.0


def test_measured_prosody_is_kept(laugh: LaughRequest) -> None:
    voiced = with_prosody(laugh, seed=5)
    assert with_prosody(voiced, seed=9) is voiced


def test_sound_only_and_motion_only(model: LaughModel) -> None:
    request = LaughRequest((Phoneme("a", 0.2), Phoneme("silence", 0.1)), intensity=0.7)
    sound_only = perform(request, None, sample_rate=RATE)
    assert sound_only.voice().size == round(request.duration * RATE)
    with pytest.raises(SynthesisError, match="without a model"):
        sound_only.motion()
    motion_only = perform(request, model, sample_rate=None)
    assert motion_only.motion().n_frames == 8
    assert motion_only.report is not None
    assert motion_only.report.frames == 8
    with pytest.raises(SynthesisError, match="silent"):
        motion_only.voice()


def test_synth_and_laugh_audio_commands_perform_the_same_laugh(
    tmp_path: Path, model: LaughModel, laugh: LaughRequest
) -> None:
    """``synth --seed 3`` moves the lips on the contour ``laugh-audio --seed 3`` voices."""
    motion, sound = tmp_path / "laugh.npz", tmp_path / "laugh.wav"
    for command in (
        ["synth", str(DEMO), "--out", str(motion), "--seed", "3", "--fps", "100"],
        ["laugh-audio", str(DEMO), "--out", str(sound), "--seed", "3", "--sample-rate", "16000"],
    ):
        subprocess.run([LAUGHLAB, *command], check=True, capture_output=True)
    performed = perform(laugh, model, fps=FPS, sample_rate=RATE, seed=3)
    np.testing.assert_allclose(read_animation(motion).values, performed.motion().values)
    with wave.open(str(sound)) as handle:
        pcm = np.frombuffer(handle.readframes(handle.getnframes()), dtype="<i2") / 32767.0
    np.testing.assert_allclose(pcm, performed.voice(), atol=2.0 / 32767.0)
