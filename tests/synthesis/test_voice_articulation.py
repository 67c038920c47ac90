"""How the laughter voice articulates: the jaw on every call, Praat's pitch, snorts and grunts."""

from __future__ import annotations

import numpy as np
import parselmouth
import pytest

from experiment.config import LAUGHS
from synthesis import LaughRequest, Phoneme
from synthesis.io import read_request
from synthesis.voice import synthesize_laugh, with_prosody
from synthesis.voice.speed import typical_laugh

RATE = 16000


def praat_f0(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pitch = parselmouth.Sound(samples, RATE).to_pitch(
        time_step=0.01, pitch_floor=75, pitch_ceiling=1000
    )
    return pitch.selected_array["frequency"], pitch.xs()


def call_f1(voice: str, intensity: float) -> tuple[np.ndarray, np.ndarray]:
    """F1 (Praat, Burg) over one long /h/-a call, and the times it was measured at."""
    phonemes = (Phoneme("fricative", 0.05), Phoneme("a", 0.3), Phoneme("silence", 0.2))
    request = LaughRequest(phonemes, intensity=intensity)
    samples = synthesize_laugh(request, sample_rate=RATE, voice=voice, room="none")
    ceiling = 5500 if voice == "female" else 5000  # Praat's advice for women and men
    formants = parselmouth.Sound(samples, RATE).to_formant_burg(
        time_step=0.005, max_number_of_formants=5, maximum_formant=ceiling
    )
    times = np.arange(0.07, 0.34, 0.01)
    return np.array([formants.get_value_at_time(1, t) for t in times]), times


@pytest.mark.parametrize("voice", ["female", "male"])
def test_f1_rises_into_each_call_as_the_jaw_opens(voice: str) -> None:
    f1, times = call_f1(voice, 0.9)
    edges = f1[(times < 0.11) | (times > 0.31)]
    middle = f1[(times > 0.16) & (times < 0.26)]
    # The jaw opens with the call's energy: F1 at its peak far above F1 at its edges.
    assert np.median(middle) > 1.25 * np.median(edges)


def test_a_titter_hardly_opens_the_mouth() -> None:
    # In the male voice: at a woman's F0 (400+ Hz) Praat's F1 follows the harmonics too
    # coarsely to tell a smaller swing from a narrower pitch range.
    swings = {}
    for intensity in (0.2, 0.9):
        f1, _ = call_f1("male", intensity)
        swings[intensity] = np.log(np.percentile(f1, 90) / np.percentile(f1, 10))
    assert swings[0.2] < 0.5 * swings[0.9]


@pytest.mark.parametrize("voice", ["female", "male"])
def test_praat_tracks_every_call_without_octave_jumps(voice: str) -> None:
    # Narrow resonances ringing at the end of a call made Praat lock onto F1 (an octave and
    # more above F0) on about a tenth of the voiced frames.
    requests = [typical_laugh(), *(read_request(path) for path in sorted(LAUGHS.glob("*.json")))]
    ratios = []
    for request in requests:
        voiced = with_prosody(request, seed=0, voice=voice)
        assert voiced.prosody is not None
        f0, times = praat_f0(synthesize_laugh(voiced, sample_rate=RATE, voice=voice))
        frames = np.clip(np.rint(times * voiced.prosody.rate).astype(int), 0, None)
        wanted = voiced.prosody.pitch[np.minimum(frames, voiced.prosody.n_frames - 1)]
        both = (f0 > 0) & (wanted > 0)
        ratios.append(f0[both] / wanted[both])
    ratio = np.concatenate(ratios)
    assert ratio.size > 150
    assert np.mean(np.abs(np.log2(ratio)) > 0.5) < 0.02


def _power_share(samples: np.ndarray, low: float, high: float) -> float:
    frequencies = np.fft.rfftfreq(samples.size, 1 / RATE)
    power = np.abs(np.fft.rfft(samples)) ** 2
    return float(power[(frequencies >= low) & (frequencies < high)].sum() / power.sum())


@pytest.mark.parametrize("voice", ["female", "male"])
def test_a_snort_is_a_nasal_burst(voice: str) -> None:
    phonemes = (Phoneme("silence", 0.1), Phoneme("ne", 0.15), Phoneme("silence", 0.2))
    samples = synthesize_laugh(
        LaughRequest(phonemes, intensity=0.6), sample_rate=RATE, voice=voice, room="none"
    )
    snort = samples[int(0.1 * RATE) : int(0.25 * RATE)]
    f0, times = praat_f0(samples)
    assert np.mean(f0[(times > 0.1) & (times < 0.25)] > 0) < 0.1  # unvoiced
    # The nasal resonance carries most of it, the nostrils' turbulence the highs.
    assert _power_share(snort, 0, 600) > 0.6
    assert _power_share(snort, 2500, 8000) > 0.025
    # Forced out: loudest early in the segment, not a swell to its middle.
    envelope = np.convolve(snort**2, np.ones(80) / 80, mode="same")
    assert np.argmax(envelope) < 0.35 * snort.size


@pytest.mark.parametrize("voice", ["female", "male"])
def test_a_grunt_is_low_and_closed_mouthed(voice: str) -> None:
    measured = {}
    for label in ("a", "grunt"):
        call = (Phoneme("fricative", 0.05), Phoneme(label, 0.14), Phoneme("silence", 0.1))
        request = LaughRequest(call * 4, intensity=0.6)
        samples = synthesize_laugh(request, sample_rate=RATE, voice=voice, room="none")
        f0, _ = praat_f0(samples)
        measured[label] = (float(np.median(f0[f0 > 0])), _power_share(samples, 0, 600))
    assert measured["grunt"][0] < 0.55 * measured["a"][0]
    # Mouth closed: the sound stays below 600 Hz (an open /a/ has most of it above).
    assert measured["grunt"][1] > 0.7
    assert measured["a"][1] < 0.3
