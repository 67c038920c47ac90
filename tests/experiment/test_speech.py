"""espeak-ng speech with phoneme timings, the disk cache, and recorded riddle parts."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from experiment.config import load_config
from experiment.errors import ExperimentError
from experiment.speech import (
    SpeechCache,
    load_recording,
    riddle_speech,
    speech_bounds,
    synthesize_speech,
)
from synthesis.audio import write_wav


@pytest.mark.parametrize(
    ("text", "voice"),
    [("Quel est le futur de « je bâille » ? Je dors !", "fr+f3"), ("I sleep!", "en-us+m2")],
)
def test_speech_has_phonemes_in_time_order(text: str, voice: str) -> None:
    speech = synthesize_speech(text, voice=voice, rate=160, pitch=60)
    assert speech.sample_rate == 22050
    assert 0.3 < speech.duration_s < 6.0
    assert np.abs(speech.samples).max() > 0.05
    starts = [p.start_s for p in speech.phonemes]
    assert len(starts) > 4
    assert starts == sorted(starts)
    assert all(p.end_s >= p.start_s for p in speech.phonemes)
    assert speech.phonemes[-1].end_s <= speech.duration_s + 1e-9
    with pytest.raises(ValueError, match="read-only"):
        speech.samples[0] = 1.0


def test_rate_changes_the_duration() -> None:
    slow = synthesize_speech(
        "Pourquoi les plongeurs plongent-ils en arrière ?", voice="fr", rate=110
    )
    fast = synthesize_speech(
        "Pourquoi les plongeurs plongent-ils en arrière ?", voice="fr", rate=220
    )
    assert fast.duration_s < 0.75 * slow.duration_s


def test_unknown_voice_and_empty_text() -> None:
    with pytest.raises(ExperimentError, match="no voice 'martian'"):
        synthesize_speech("Bonjour", voice="martian")
    with pytest.raises(ExperimentError, match="nothing to say"):
        synthesize_speech("  ", voice="fr")


def test_cache_returns_the_same_speech(tmp_path: Path) -> None:
    cache = SpeechCache(tmp_path / "cache")
    first = cache.speak("Je dors !", voice="fr+m1", rate=150, pitch=50)
    files = sorted(p.suffix for p in (tmp_path / "cache").iterdir())
    assert files == [".json", ".npy"]
    again = SpeechCache(tmp_path / "cache").speak("Je dors !", voice="fr+m1", rate=150, pitch=50)
    assert again.phonemes == first.phonemes
    np.testing.assert_allclose(again.samples, first.samples, atol=1 / 32768)
    other = cache.speak("Je dors !", voice="fr+m1", rate=151, pitch=50)
    assert len(list((tmp_path / "cache").iterdir())) == 4
    assert other.duration_s != pytest.approx(first.duration_s, abs=1e-6) or other is not first


def test_a_half_written_cache_entry_is_spoken_again(tmp_path: Path) -> None:
    cache = SpeechCache(tmp_path)
    cache.speak("Jonathan !", voice="fr", rate=150, pitch=50)
    for path in tmp_path.glob("*.npy"):
        path.write_bytes(b"truncated")
    speech = cache.speak("Jonathan !", voice="fr", rate=150, pitch=50)
    assert speech.duration_s > 0.2


def test_recording_with_labels(tmp_path: Path, rng: np.random.Generator) -> None:
    wav = tmp_path / "answer.wav"
    write_wav(wav, 0.1 * rng.standard_normal(8000), 16000)
    labels = tmp_path / "answer.lab"
    labels.write_text("0 2000000 Z\n2000000 5000000 @\n\n", encoding="utf-8")
    speech = load_recording(wav, labels)
    assert speech.sample_rate == 16000
    assert [(p.label, p.start_s, p.end_s) for p in speech.phonemes] == [
        ("Z", 0.0, 0.2),
        ("@", 0.2, 0.5),
    ]
    labels.write_text("0 2000000 Z\n5 1 x\n", encoding="utf-8")
    with pytest.raises(ExperimentError, match=r"answer.lab: line 2: end must be after start"):
        load_recording(wav, labels)
    labels.write_text("zero two Z\n", encoding="utf-8")
    with pytest.raises(ExperimentError, match=r"line 1: expected 'start end label'"):
        load_recording(wav, labels)
    with pytest.raises(ExperimentError, match="no such audio file"):
        load_recording(tmp_path / "absent.wav")


def test_speech_bounds_find_the_loud_part() -> None:
    rate = 16000
    samples = np.zeros(rate * 2)
    samples[8000:16000] = 0.5 * np.sin(np.arange(8000) / 5)
    start, end = speech_bounds(samples, rate)
    assert start == pytest.approx(0.5, abs=0.011)
    assert end == pytest.approx(1.0, abs=0.011)
    assert speech_bounds(np.zeros(100), rate) == (0.0, 0.0)


def test_a_recorded_riddle_part_replaces_text_to_speech(
    study_file: Callable[..., Path], tmp_path: Path, rng: np.random.Generator
) -> None:
    write_wav(tmp_path / "question.wav", 0.1 * rng.standard_normal(12000), 24000)
    (tmp_path / "question.lab").write_text("0 5000000 k\n", encoding="utf-8")
    card = 'card = ["Quel est le futur de « je bâille » ?", "Je dors !"]'
    path = study_file(
        replace={card: f'{card}\nquestion_audio = "question.wav"\nquestion_labels = "question.lab"'}
    )
    config = load_config(path)
    riddle = config.riddle("bailler")
    cache = SpeechCache(tmp_path / "cache")
    recorded = riddle_speech(riddle, "question", voice=config.voice, cache=cache)
    assert (recorded.sample_rate, recorded.duration_s) == (24000, 0.5)
    assert [p.label for p in recorded.phonemes] == ["k"]
    spoken = riddle_speech(riddle, "answer", voice=config.voice, cache=cache)
    assert spoken.sample_rate == 22050
    missing = study_file(replace={card: f'{card}\nanswer_audio = "absent.wav"'})
    with pytest.raises(ExperimentError, match=r"riddle 'bailler': no such recording"):
        load_config(missing)
