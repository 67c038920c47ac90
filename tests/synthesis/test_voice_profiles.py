"""The two laughter voices, and what makes the voice a laugh: decline, timbre, soft bursts, room."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import parselmouth
import pytest

from app.cli import main
from synthesis import LaughRequest, Phoneme, SynthesisError
from synthesis.audio import read_audio
from synthesis.phonemes import VOICED
from synthesis.voice import VOICES, synthesize_laugh
from synthesis.voice.speed import typical_laugh
from synthesis.voice.voices import ROOM_TAIL_SECONDS

RATE = 16000


def praat_f0(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pitch = parselmouth.Sound(samples, RATE).to_pitch(
        time_step=0.01, pitch_floor=75, pitch_ceiling=1000
    )
    return np.nan_to_num(pitch.selected_array["frequency"]), pitch.xs()


def call_spans(request: LaughRequest) -> list[tuple[int, int]]:
    bounds = np.round(request.boundaries * RATE).astype(int)
    return [(bounds[k], bounds[k + 1]) for k, p in enumerate(request.phonemes) if p.label in VOICED]


@pytest.mark.parametrize("voice", ["female", "male"])
def test_a_loud_laugh_is_not_clipped(voice: str) -> None:
    samples = synthesize_laugh(typical_laugh(intensity=1.0), sample_rate=RATE, voice=voice)
    assert np.isfinite(samples).all()
    # Below the limiter: the level comes from the contour, not from squashing peaks.
    assert 0.1 < np.abs(samples).max() < 0.99


@pytest.mark.parametrize("voice", ["female", "male"])
def test_calls_decline_in_loudness_and_pitch_across_the_bout(voice: str) -> None:
    request = typical_laugh()
    samples = synthesize_laugh(request, sample_rate=RATE, seed=2, voice=voice)
    spans = call_spans(request)
    rms = [np.sqrt(np.mean(samples[a:b] ** 2)) for a, b in spans]
    assert rms[0] > 1.4 * rms[-1]
    f0, times = praat_f0(samples)
    medians = []
    for a, b in spans:
        inside = f0[(times > a / RATE + 0.02) & (times < b / RATE - 0.02)]
        medians.append(np.median(inside[inside > 0]))
    assert medians[0] > 1.25 * medians[-1]


def test_the_voices_differ_in_register_and_tract() -> None:
    request = typical_laugh()
    female = synthesize_laugh(request, sample_rate=RATE, voice="female")
    male = synthesize_laugh(request, sample_rate=RATE, voice="male")
    f0_female, f0_male = praat_f0(female)[0], praat_f0(male)[0]
    ratio = np.median(f0_female[f0_female > 0]) / np.median(f0_male[f0_male > 0])
    expected = VOICES["female"].f0_mean / VOICES["male"].f0_mean
    # Not the full ratio: the female contour's peaks are held under Praat's 900 Hz margin.
    assert 1.25 < ratio <= 1.05 * expected
    assert VOICES["male"].formant_scale < VOICES["female"].formant_scale


def _spectral_centroid(samples: np.ndarray, sample_rate: int) -> float:
    spectrum = np.abs(np.fft.rfft(samples)) ** 2
    frequencies = np.fft.rfftfreq(samples.size, 1 / sample_rate)
    return float(np.sum(frequencies * spectrum) / np.sum(spectrum))


def test_intensity_changes_the_timbre_not_only_the_gain() -> None:
    phonemes = typical_laugh().phonemes
    rate = 44100  # at 16 kHz the sharpest closures would alias and are held back
    soft = synthesize_laugh(LaughRequest(phonemes, intensity=0.15), sample_rate=rate, seed=1)
    loud = synthesize_laugh(LaughRequest(phonemes, intensity=0.95), sample_rate=rate, seed=1)
    bounds = np.round(LaughRequest(phonemes).boundaries * rate).astype(int)
    spans = [(bounds[k], bounds[k + 1]) for k, p in enumerate(phonemes) if p.label in VOICED]
    soft_calls = np.concatenate([soft[a:b] for a, b in spans])
    loud_calls = np.concatenate([loud[a:b] for a, b in spans])
    # A giggle is breathy and lax, a belly laugh pressed and open: the loud calls are brighter
    # (independent of level: the centroid does not change with gain).
    assert _spectral_centroid(loud_calls, rate) > 1.1 * _spectral_centroid(soft_calls, rate)
    f0_soft = praat_f0(synthesize_laugh(LaughRequest(phonemes, intensity=0.15), sample_rate=RATE))[
        0
    ]
    f0_loud = praat_f0(synthesize_laugh(LaughRequest(phonemes, intensity=0.95), sample_rate=RATE))[
        0
    ]
    spread = [
        np.log(np.percentile(f[f > 0], 95) / np.percentile(f[f > 0], 5)) for f in (f0_soft, f0_loud)
    ]
    assert spread[1] > 1.2 * spread[0]


@pytest.mark.parametrize("label", ["click", "plosive"])
def test_clicks_and_plosives_are_soft(label: str) -> None:
    phonemes = (Phoneme("silence", 0.1), Phoneme(label, 0.1), Phoneme("silence", 0.1))
    samples = synthesize_laugh(LaughRequest(phonemes), sample_rate=RATE, seed=4, room="none")
    burst = samples[int(0.1 * RATE) : int(0.2 * RATE)]
    sounding = burst[np.abs(burst) > 1e-6]
    crest = np.abs(burst).max() / np.sqrt(np.mean(sounding**2))
    # Noise with a raised-cosine attack, not a spike: an explosive "pop" has a far higher crest.
    assert crest < 5.0


def test_the_room_rings_into_a_pause_and_then_stops() -> None:
    phonemes = (Phoneme("a", 0.2), Phoneme("silence", 0.5))
    request = LaughRequest(phonemes)
    room = synthesize_laugh(request, sample_rate=RATE, seed=3)
    dry = synthesize_laugh(request, sample_rate=RATE, seed=3, room="none")
    call = np.sqrt(np.mean(room[: int(0.2 * RATE)] ** 2))
    tail = room[int(0.26 * RATE) : int(0.3 * RATE)]
    assert not dry[int(0.26 * RATE) :].any()
    assert 1e-4 * call < np.sqrt(np.mean(tail**2)) < 0.1 * call
    stop = int((0.2 + 0.03 + ROOM_TAIL_SECONDS) * RATE) + 1
    assert not room[stop:].any()


@pytest.mark.parametrize(
    ("options", "quoted"),
    [({"voice": "child"}, "voice='child'"), ({"room": "hall"}, "room='hall'")],
)
def test_unknown_voice_or_room_is_refused(options: dict, quoted: str) -> None:
    with pytest.raises(SynthesisError, match=quoted):
        synthesize_laugh(typical_laugh(), **options)


def test_laugh_audio_takes_the_voice(tmp_path: Path) -> None:
    request = tmp_path / "laugh.json"
    request.write_text(
        '{"phonemes": [{"label": "fricative", "duration": 0.06}, {"label": "a", "duration": 0.2}]}'
    )
    outputs = {}
    for voice in ("female", "male"):
        out = tmp_path / f"{voice}.wav"
        args = ["laugh-audio", str(request), "--out", str(out), "--voice", voice]
        assert main([*args, "--sample-rate", str(RATE)]) == 0
        outputs[voice], _ = read_audio(out)
    f0 = {voice: np.median(praat_f0(x)[0][praat_f0(x)[0] > 0]) for voice, x in outputs.items()}
    assert f0["female"] > 1.3 * f0["male"]


def test_synth_takes_the_voice_whose_contour_the_lips_follow(tmp_path: Path) -> None:
    request = tmp_path / "laugh.json"
    request.write_text(
        '{"phonemes": [{"label": "fricative", "duration": 0.06}, {"label": "a", "duration": 0.3}]}'
    )
    motions = {}
    for voice in ("female", "male"):
        out = tmp_path / f"{voice}.npz"
        assert main(["synth", str(request), "--out", str(out), "--voice", voice]) == 0
        with np.load(out) as data:
            motions[voice] = {key: data[key] for key in data.files}
    assert motions["female"].keys() == motions["male"].keys()
    assert any(
        not np.array_equal(motions["female"][key], motions["male"][key])
        for key in motions["female"]
        if motions["female"][key].dtype.kind == "f"
    )
