"""Prosody through Praat: synthetic calls of known pitch, real files, espeak-ng speech."""

from __future__ import annotations

import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import parselmouth
import pytest
from scipy.io import wavfile

from synthesis import SynthesisError, extract_prosody
from synthesis.prosody import prosody_from_file


def _call(sample_rate: int, rng: np.random.Generator, *, seconds: float = 1.0) -> np.ndarray:
    """0.3 s silence, a 220 Hz glottal-like pulse train with a little noise, 0.3 s silence."""
    n = round(seconds * sample_rate)
    t = np.arange(n) / sample_rate
    phase = (220.0 * t) % 1.0
    pulses = np.exp(-phase * 12.0) - 1.0 / 12.0  # a decaying pulse per period, near zero mean
    signal = 0.2 * pulses + 0.002 * rng.standard_normal(n)
    signal[(t < 0.3) | (t >= seconds - 0.3)] = 0.0
    return signal


def _voiced_middle(pitch: np.ndarray, rate: float = 100.0) -> np.ndarray:
    """Frames well inside the voiced part (0.35 s .. 0.65 s)."""
    return pitch[round(0.35 * rate) : round(0.65 * rate)]


@pytest.mark.parametrize("sample_rate", [22050, 48000])
def test_220_hz_call_is_measured_at_220_hz(sample_rate: int, rng: np.random.Generator) -> None:
    prosody = extract_prosody(_call(sample_rate, rng), sample_rate)
    assert prosody.rate == 100.0
    assert prosody.n_frames == 100
    middle = _voiced_middle(prosody.pitch)
    assert (middle > 0).all()
    np.testing.assert_allclose(middle, 220.0, rtol=0.02)
    # Silence is unvoiced and silent.
    assert (prosody.pitch[:25] == 0).all()
    assert (prosody.pitch[-25:] == 0).all()
    assert prosody.energy[:20].max() < 1e-3 < prosody.energy[40:60].min()


def test_energy_is_the_rms_amplitude() -> None:
    sample_rate = 16000
    t = np.arange(sample_rate * 2) / sample_rate
    prosody = extract_prosody(0.05 * np.sin(2 * np.pi * 300.0 * t), sample_rate)
    np.testing.assert_allclose(prosody.energy[20:-20], 0.05 / np.sqrt(2), rtol=0.01)
    np.testing.assert_allclose(prosody.pitch[20:-20], 300.0, rtol=0.01)


def test_frames_are_aligned_to_the_request_clock(rng: np.random.Generator) -> None:
    """Frame i describes time i / rate: a voiced onset at 0.30 s shows at frame 30 or 31."""
    prosody = extract_prosody(_call(22050, rng), 22050)
    first_voiced = int(np.flatnonzero(prosody.pitch > 0)[0])
    assert 29 <= first_voiced <= 33


@pytest.mark.parametrize(
    ("seconds", "rate", "frames"), [(1.234, 100.0, 123), (0.5, 200.0, 100), (2.0, 25.0, 50)]
)
def test_length_is_duration_times_rate(seconds: float, rate: float, frames: int) -> None:
    sample_rate = 8000
    samples = np.zeros(round(seconds * sample_rate))
    assert extract_prosody(samples, sample_rate, rate=rate).n_frames == frames


def test_digital_silence_has_zero_energy_and_pitch() -> None:
    prosody = extract_prosody(np.zeros(16000), 16000)
    assert (prosody.pitch == 0).all()
    assert (prosody.energy == 0).all()


def test_sound_shorter_than_praat_windows() -> None:
    prosody = extract_prosody(np.full(200, 0.1), 16000)
    assert prosody.n_frames == 1
    assert prosody.pitch.tolist() == [0.0]
    assert prosody.energy[0] == pytest.approx(0.1)


def test_channels_are_mixed(rng: np.random.Generator) -> None:
    mono = _call(22050, rng)
    stereo = np.column_stack([mono, mono])
    np.testing.assert_allclose(
        extract_prosody(stereo, 22050).pitch, extract_prosody(mono, 22050).pitch
    )


@pytest.mark.parametrize(
    ("samples", "options", "message"),
    [
        (np.array([0.0, np.nan]), {}, "finite"),
        (np.zeros((2, 2, 2)), {}, "shape"),
        (np.zeros(100), {"rate": 0.0}, "rate=0.0"),
        (np.zeros(100), {"pitch_floor": 500.0, "pitch_ceiling": 400.0}, "pitch_ceiling=400.0"),
    ],
)
def test_bad_arguments(samples: np.ndarray, options: dict[str, float], message: str) -> None:
    with pytest.raises(SynthesisError, match=message):
        extract_prosody(samples, 16000, **options)


@pytest.mark.parametrize("sample_rate", [22050, 48000])
@pytest.mark.parametrize("suffix", ["wav", "flac"])
def test_stereo_files_of_any_rate(
    tmp_path: Path, rng: np.random.Generator, sample_rate: int, suffix: str
) -> None:
    mono = _call(sample_rate, rng)
    path = tmp_path / f"call.{suffix}"
    if suffix == "wav":
        stereo = np.column_stack([mono, 0.5 * mono])
        wavfile.write(path, sample_rate, np.round(stereo * 32767).astype(np.int16))
    else:
        sound = parselmouth.Sound(np.vstack([mono, 0.5 * mono]), sampling_frequency=sample_rate)
        sound.save(str(path), parselmouth.SoundFileFormat.FLAC)
    prosody = prosody_from_file(path)
    assert prosody.n_frames == 100
    np.testing.assert_allclose(_voiced_middle(prosody.pitch), 220.0, rtol=0.02)


def test_unreadable_file_names_the_path(tmp_path: Path) -> None:
    path = tmp_path / "noise.wav"
    path.write_bytes(b"RIFF not really")
    with pytest.raises(SynthesisError, match=r"noise\.wav: "):
        prosody_from_file(path)
    with pytest.raises(SynthesisError, match=r"missing\.wav: "):
        prosody_from_file(tmp_path / "missing.wav")


@pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng is not installed")
def test_espeak_speech_has_plausible_pitch(tmp_path: Path) -> None:
    path = tmp_path / "speech.wav"
    subprocess.run(
        ["espeak-ng", "-w", str(path), "Why did the chicken cross the road?"], check=True
    )
    prosody = prosody_from_file(path)
    voiced = prosody.pitch[prosody.pitch > 0]
    assert voiced.size > 0.2 * prosody.n_frames
    assert 70.0 < np.median(voiced) < 300.0
    assert 1e-3 < np.median(prosody.energy[prosody.pitch > 0]) < 0.7


def test_five_seconds_in_a_few_milliseconds(rng: np.random.Generator) -> None:
    samples = 0.1 * rng.standard_normal(5 * 22050)
    extract_prosody(samples, 22050)  # the first call loads Praat
    start = time.perf_counter()
    extract_prosody(samples, 22050)
    assert time.perf_counter() - start < 0.2  # ~10 ms here; generous for busy CI machines
