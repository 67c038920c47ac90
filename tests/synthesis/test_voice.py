"""The laughter voice: pitch measured back by Praat, loudness, silences, determinism, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import parselmouth
import pytest

from app.cli import main
from synthesis import LaughRequest, Phoneme, Prosody, SynthesisError
from synthesis.audio import read_audio
from synthesis.phonemes import PHONEMES, VOICED
from synthesis.prosody import extract_prosody
from synthesis.voice import natural_prosody, synthesize_laugh
from synthesis.voice.speed import typical_laugh

EDGE_SECONDS = 0.03
"""Frames this close to a segment boundary are not compared: Praat's 40 ms window straddles it."""


def praat_pitch(samples: np.ndarray, sample_rate: int) -> tuple[np.ndarray, np.ndarray]:
    """Praat's F0 (0 = unvoiced) and its frame times."""
    pitch = parselmouth.Sound(samples, sample_rate).to_pitch(
        time_step=0.01, pitch_floor=75, pitch_ceiling=1000
    )
    return np.nan_to_num(pitch.selected_array["frequency"]), pitch.xs()


def compared_frames(
    request: LaughRequest, prosody: Prosody, samples: np.ndarray, sample_rate: int
) -> tuple[np.ndarray, np.ndarray]:
    """Measured and requested F0 on frames voiced in both, inside voiced segments, off edges."""
    measured, times = praat_pitch(samples, sample_rate)
    bounds = request.boundaries
    segment = np.clip(np.searchsorted(bounds, times, side="right") - 1, 0, len(bounds) - 2)
    to_edge = np.minimum(times - bounds[segment], bounds[segment + 1] - times)
    voiced_class = np.isin(np.array(request.labels)[segment], list(VOICED))
    frame = np.clip(np.rint(times * prosody.rate).astype(int), 0, prosody.n_frames - 1)
    voiced = prosody.pitch > 0
    requested = np.interp(times, np.flatnonzero(voiced) / prosody.rate, prosody.pitch[voiced])
    keep = (measured > 0) & voiced[frame] & voiced_class & (to_edge > EDGE_SECONDS)
    return measured[keep], requested[keep]


def random_calls(rng: np.random.Generator, n_calls: int = 6) -> LaughRequest:
    """/h/-call-pause triplets with a random F0 arc per call, as prosody at 100 frames/s."""
    phonemes: list[Phoneme] = []
    for _ in range(n_calls):
        vowel = str(rng.choice(["a", "e", "o", "ic", "vowel", "cackle"]))
        phonemes += [
            Phoneme("fricative", round(float(rng.uniform(0.04, 0.08)), 2)),
            Phoneme(vowel, round(float(rng.uniform(0.12, 0.2)), 2)),
            Phoneme("silence", round(float(rng.uniform(0.04, 0.1)), 2)),
        ]
    bounds = np.concatenate([[0.0], np.cumsum([p.duration for p in phonemes])])
    n_frames = round(bounds[-1] * 100)
    times = np.arange(n_frames) / 100
    segment = np.clip(np.searchsorted(bounds, times, side="right") - 1, 0, len(phonemes) - 1)
    pitch, energy = np.zeros(n_frames), np.zeros(n_frames)
    for k, phoneme in enumerate(phonemes):
        frames = segment == k
        u = (times[frames] - bounds[k]) / phoneme.duration
        if phoneme.label in VOICED:
            start, top, end = rng.uniform(180, 600), rng.uniform(1.0, 1.15), rng.uniform(0.75, 0.95)
            pitch[frames] = start * np.interp(u, [0, 0.3, 1], [1, top, end])
            energy[frames] = rng.uniform(0.01, 0.05) * np.interp(u, [0, 0.15, 1], [0.3, 1, 0.4])
        elif phoneme.label == "fricative":
            energy[frames] = 0.004
    return LaughRequest(tuple(phonemes), prosody=Prosody(100.0, pitch, energy))


@pytest.mark.parametrize("sample_rate", [16000, 44100])
def test_praat_pitch_follows_the_requested_contour(
    rng: np.random.Generator, sample_rate: int
) -> None:
    request = random_calls(rng)
    assert request.prosody is not None
    samples = synthesize_laugh(request, sample_rate=sample_rate, seed=3)
    measured, requested = compared_frames(request, request.prosody, samples, sample_rate)
    assert measured.size > 40
    np.testing.assert_array_less(np.abs(measured / requested - 1), 0.05)


def test_a_flat_220_hz_call_measures_220_hz() -> None:
    request = LaughRequest(
        (Phoneme("a", 0.6),), prosody=Prosody(100.0, np.full(60, 220.0), np.full(60, 0.03))
    )
    samples = synthesize_laugh(request, sample_rate=44100)
    measured, times = praat_pitch(samples, 44100)
    middle = measured[(times > 0.1) & (times < 0.5)]
    assert middle.size >= 35
    np.testing.assert_allclose(middle, 220.0, rtol=0.02)
    assert np.median(middle) == pytest.approx(220.0, rel=0.005)


@pytest.mark.parametrize("rate", [50.0, 200.0])
def test_prosody_at_other_frame_rates_is_followed(rate: float) -> None:
    n_frames = round(0.5 * rate)
    pitch = np.linspace(450.0, 300.0, n_frames)
    prosody = Prosody(rate, pitch, np.full(n_frames, 0.02))
    request = LaughRequest((Phoneme("e", 0.5),), prosody=prosody)
    samples = synthesize_laugh(request, sample_rate=22050)
    measured, requested = compared_frames(request, prosody, samples, 22050)
    assert measured.size > 35
    np.testing.assert_array_less(np.abs(measured / requested - 1), 0.03)


def test_natural_contour_is_followed_and_falls_across_the_bout() -> None:
    request = typical_laugh()
    samples = synthesize_laugh(request, sample_rate=16000, seed=5)
    prosody = natural_prosody(request.phonemes, intensity=request.intensity, seed=5)
    measured, requested = compared_frames(request, prosody, samples, 16000)
    np.testing.assert_array_less(np.abs(measured / requested - 1), 0.05)
    call_means = _call_means(request, prosody)
    assert len(call_means) == 6
    assert call_means[0] > 1.3 * call_means[-1]
    assert np.mean(np.diff(call_means) < 0) >= 0.8
    # Measured, not just requested: the last call is far lower than the first.
    pitch, times = praat_pitch(samples, 16000)
    first, last = pitch[(times > 0.38) & (times < 0.46)], pitch[(times > 1.52) & (times < 1.6)]
    assert np.median(first[first > 0]) > 1.3 * np.median(last[last > 0])


def _call_means(request: LaughRequest, prosody: Prosody) -> list[float]:
    times = np.arange(prosody.n_frames) / prosody.rate
    means = []
    for k, phoneme in enumerate(request.phonemes):
        start, end = request.boundaries[k], request.boundaries[k + 1]
        inside = (times >= start) & (times < end) & (prosody.pitch > 0)
        if phoneme.label in VOICED:
            means.append(float(np.mean(prosody.pitch[inside])))
    return means


def test_each_natural_call_rises_then_falls() -> None:
    request = typical_laugh()
    prosody = natural_prosody(request.phonemes, intensity=0.8)
    times = np.arange(prosody.n_frames) / prosody.rate
    for k, phoneme in enumerate(request.phonemes):
        if phoneme.label not in VOICED:
            continue
        inside = (times >= request.boundaries[k]) & (times < request.boundaries[k + 1])
        contour = prosody.pitch[inside]
        assert (contour > 0).all()
        top = int(np.argmax(contour))
        assert 0 < top < contour.size - 1
        assert contour[-1] < contour[0]


def test_a_new_bout_starts_high_again() -> None:
    # Two bouts of four calls, separated by an inhalation: F0 falls within each bout.
    call = (Phoneme("fricative", 0.05), Phoneme("a", 0.12), Phoneme("silence", 0.05))
    phonemes = (*call * 4, Phoneme("fricative", 0.4), *call * 4)
    request = LaughRequest(phonemes)
    means = _call_means(request, natural_prosody(phonemes, intensity=0.8, seed=4))
    assert means[0] > means[3]
    assert means[4] > means[7]
    assert means[4] > 1.2 * means[3]


def test_intensity_widens_the_pitch_range_and_raises_loudness() -> None:
    phonemes = typical_laugh().phonemes
    soft = natural_prosody(phonemes, intensity=0.1, seed=2)
    loud = natural_prosody(phonemes, intensity=0.9, seed=2)
    soft_f0, loud_f0 = soft.pitch[soft.pitch > 0], loud.pitch[loud.pitch > 0]
    assert np.log(loud_f0.max() / loud_f0.min()) > 1.3 * np.log(soft_f0.max() / soft_f0.min())
    rms = [
        np.sqrt(np.mean(synthesize_laugh(LaughRequest(phonemes, intensity=x)) ** 2))
        for x in (0.1, 0.5, 0.9)
    ]
    assert rms[0] < rms[1] < rms[2]
    assert rms[2] > 2.0 * rms[0]


def test_f0_mean_sets_the_natural_register() -> None:
    phonemes = typical_laugh().phonemes
    low = natural_prosody(phonemes, f0_mean=250.0)
    high = natural_prosody(phonemes, f0_mean=420.0)
    voiced = low.pitch > 0
    ratio = np.median(high.pitch[voiced] / low.pitch[voiced])
    assert ratio == pytest.approx(420 / 250, rel=0.02)


def test_output_energy_measures_back_as_requested() -> None:
    # The corpus renders a contour and measures it back through Praat: the two must agree.
    phonemes = typical_laugh().phonemes
    prosody = natural_prosody(phonemes, intensity=0.8, seed=1)
    samples = synthesize_laugh(LaughRequest(phonemes, prosody=prosody), sample_rate=16000)
    measured = extract_prosody(samples, 16000)
    loud = prosody.energy > 0.3 * prosody.energy.max()
    ratio = measured.energy[loud] / prosody.energy[loud]
    assert np.median(ratio) == pytest.approx(1.0, abs=0.1)
    assert np.percentile(ratio, 10) > 0.7
    assert np.percentile(ratio, 90) < 1.3


@pytest.mark.parametrize("sample_rate", [8000, 16000, 22050, 44100, 48000])
@pytest.mark.parametrize("seconds", [0.0371, 0.5, 1.2345])
def test_output_is_finite_in_range_and_of_the_right_length(
    sample_rate: int, seconds: float
) -> None:
    request = LaughRequest((Phoneme("fricative", 0.03), Phoneme("a", seconds)), intensity=1.0)
    samples = synthesize_laugh(request, sample_rate=sample_rate)
    assert samples.dtype == np.float64
    assert samples.shape == (round(request.duration * sample_rate),)
    assert np.isfinite(samples).all()
    assert np.abs(samples).max() <= 1.0
    assert np.abs(samples).max() > 1e-3


def test_loud_requested_energy_is_limited_not_clipped() -> None:
    prosody = Prosody(100.0, np.full(50, 300.0), np.full(50, 2.0))
    samples = synthesize_laugh(LaughRequest((Phoneme("a", 0.5),), prosody=prosody))
    assert np.abs(samples).max() == pytest.approx(0.99)


def test_every_class_renders(rng: np.random.Generator) -> None:
    labels = list(PHONEMES)
    rng.shuffle(labels)
    phonemes = tuple(Phoneme(label, 0.15) for label in labels)
    # The dry voice: in a room, the pauses hold the room's tail (see test_voice_profiles.py).
    samples = synthesize_laugh(LaughRequest(phonemes), sample_rate=16000, seed=1, room="none")
    assert np.isfinite(samples).all()
    starts = np.round(LaughRequest(phonemes).boundaries * 16000).astype(int)
    for k, label in enumerate(labels):
        part = samples[starts[k] : starts[k + 1]]
        middle = part[int(0.3 * part.size) : int(0.9 * part.size)]
        if label in {"silence", "glotstop"}:
            assert not middle.any(), label
        elif label != "plosive":  # a plosive's middle is its closure
            assert np.sqrt(np.mean(middle**2)) > 1e-4, label


def test_silence_is_silent_and_sound_starts_with_its_phoneme() -> None:
    phonemes = (
        Phoneme("silence", 0.2),
        Phoneme("a", 0.2),
        Phoneme("silence", 0.3),
        Phoneme("e", 0.2),
        Phoneme("glotstop", 0.1),
    )
    samples = synthesize_laugh(LaughRequest(phonemes), sample_rate=16000, room="none")
    assert not samples[: int(0.2 * 16000)].any()
    assert np.abs(samples[int(0.21 * 16000) : int(0.23 * 16000)]).max() > 1e-3
    assert not samples[int(0.45 * 16000) : int(0.68 * 16000)].any()
    assert not samples[int(0.93 * 16000) :].any()
    only_silence = synthesize_laugh(LaughRequest((Phoneme("silence", 0.4),)), room="none")
    assert only_silence.shape == (17640,)
    assert not only_silence.any()


def test_unvoiced_frames_of_a_vowel_are_whispered() -> None:
    prosody = Prosody(100.0, np.zeros(40), np.full(40, 0.02))
    samples = synthesize_laugh(LaughRequest((Phoneme("a", 0.4),), prosody=prosody), room="none")
    pitch, _ = praat_pitch(samples, 44100)
    assert np.sqrt(np.mean(samples**2)) > 0.01
    assert np.mean(pitch > 0) < 0.1


def test_same_seed_same_samples_other_seed_other_samples() -> None:
    request = typical_laugh()
    first = synthesize_laugh(request, sample_rate=16000, seed=7)
    again = synthesize_laugh(request, sample_rate=16000, seed=7)
    other = synthesize_laugh(request, sample_rate=16000, seed=8)
    np.testing.assert_array_equal(first, again)
    assert not np.allclose(first, other)
    with_prosody = LaughRequest(request.phonemes, prosody=natural_prosody(request.phonemes))
    a = synthesize_laugh(with_prosody, sample_rate=16000, seed=1)
    b = synthesize_laugh(with_prosody, sample_rate=16000, seed=2)
    assert not np.allclose(a, b)  # the noise sources differ even when the contour is given


@pytest.mark.parametrize(
    ("options", "quoted"),
    [
        ({"sample_rate": 4000}, "sample_rate=4000"),
        ({"sample_rate": 16000.0}, "sample_rate=16000.0"),
        ({"sample_rate": 400000}, "sample_rate=400000"),
        ({"seed": -1}, "seed=-1"),
        ({"f0_mean": 20.0}, "f0_mean=20.0"),
    ],
)
def test_bad_options_raise_quoting_the_value(options: dict, quoted: str) -> None:
    with pytest.raises(SynthesisError, match=quoted):
        synthesize_laugh(typical_laugh(), **options)


@pytest.mark.parametrize("wrong", [5000.0, 10.0])
def test_pitch_in_the_wrong_unit_is_refused(wrong: float) -> None:
    pitch = np.full(20, 300.0)
    pitch[7] = wrong
    request = LaughRequest((Phoneme("a", 0.2),), prosody=Prosody(100.0, pitch, np.full(20, 0.02)))
    with pytest.raises(SynthesisError, match=rf"pitch={wrong!r} Hz at frame 7"):
        synthesize_laugh(request)


@pytest.mark.parametrize(
    ("options", "quoted"),
    [({"intensity": 1.5}, "intensity=1.5"), ({"rate": 0.0}, "rate=0.0")],
)
def test_natural_prosody_rejects_bad_options(options: dict, quoted: str) -> None:
    with pytest.raises(SynthesisError, match=quoted):
        natural_prosody(typical_laugh().phonemes, **options)


def test_natural_prosody_covers_the_request() -> None:
    request = typical_laugh()
    prosody = natural_prosody(request.phonemes, rate=100.0)
    assert prosody.n_frames == round(request.duration * 100)
    LaughRequest(request.phonemes, prosody=prosody)  # accepted as covering the phonemes
    times = np.arange(prosody.n_frames) / prosody.rate
    segment = np.searchsorted(request.boundaries, times, side="right") - 1
    in_voiced = np.isin(np.array(request.labels)[segment], list(VOICED))
    assert ((prosody.pitch > 0) == in_voiced).all()


def test_laugh_audio_command_writes_the_laugh(tmp_path: Path) -> None:
    request_path = tmp_path / "laugh.json"
    n_frames = 45
    pitch = [0.0] * 6 + [400.0 - 2 * i for i in range(30)] + [0.0] * 9
    request_path.write_text(
        json.dumps(
            {
                "phonemes": [
                    {"label": "fricative", "duration": 0.06},
                    {"label": "a", "duration": 0.3},
                    {"label": "silence", "duration": 0.09},
                ],
                "prosody": {"rate": 100, "pitch": pitch, "energy": [0.02] * n_frames},
                "intensity": 0.8,
            }
        )
    )
    out = tmp_path / "laugh.wav"
    status = main(["laugh-audio", str(request_path), "--out", str(out), "--sample-rate", "16000"])
    assert status == 0
    samples, sample_rate = read_audio(out)
    assert sample_rate == 16000
    assert samples.size == round(0.45 * 16000)
    assert np.abs(samples).max() > 0.01


def test_laugh_audio_command_reports_a_bad_request(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    request_path = tmp_path / "laugh.json"
    request_path.write_text(json.dumps({"phonemes": [{"label": "zz", "duration": 0.1}]}))
    status = main(["laugh-audio", str(request_path), "--out", str(tmp_path / "x.wav")])
    assert status == 2
    error = capsys.readouterr().err
    assert error.startswith("laughlab: error:")
    assert "zz" in error
