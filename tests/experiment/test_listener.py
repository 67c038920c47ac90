"""The listener trigger on riddles told by espeak-ng voices, and ``laughlab listen``."""

from __future__ import annotations

import dataclasses
import json
import subprocess
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from experiment.config import ListenerConfig, StudyConfig
from experiment.errors import ExperimentError
from experiment.listener import SAMPLE_RATE, Listener, listen_pcm
from experiment.simulate import Telling, tell_riddle
from experiment.speech import SpeechCache
from synthesis.audio import write_wav

Cli = Callable[..., subprocess.CompletedProcess[str]]
VOICES = [("fr", "fr+m1"), ("fr", "fr+f2"), ("en", "en+m3"), ("en", "en-us+f4")]


def telling(
    config: StudyConfig, cache: SpeechCache, rng: np.random.Generator, **options: object
) -> Telling:
    defaults: dict[str, object] = {"voice": "fr+m1", "rate": 160, "pause_s": 1.4}
    riddle = config.riddles[int(options.pop("riddle", 0))]  # type: ignore[call-overload]
    return tell_riddle(riddle, cache=cache, rng=rng, **{**defaults, **options})  # type: ignore[arg-type]


@pytest.mark.parametrize("pause_s", [0.9, 1.4, 2.0])
@pytest.mark.parametrize(("language", "voice"), VOICES)
def test_triggers_after_the_answer_within_a_second(
    *,
    french: StudyConfig,
    english: StudyConfig,
    speech_cache: SpeechCache,
    rng: np.random.Generator,
    language: str,
    voice: str,
    pause_s: float,
) -> None:
    config = french if language == "fr" else english
    told = telling(config, speech_cache, rng, voice=voice, pause_s=pause_s, riddle=int(pause_s))
    result = listen_pcm(told.pcm, config.listener)
    assert result.trigger is not None
    assert result.trigger.reason == "answer_end"
    assert told.answer_end_s < result.trigger.time_s < told.answer_end_s + 1.0
    assert len(result.segments) >= 2
    assert result.segments[-1][0] == pytest.approx(told.answer_start_s, abs=0.1)


def test_a_hesitation_inside_the_question_does_not_trigger(
    french: StudyConfig, speech_cache: SpeechCache, rng: np.random.Generator
) -> None:
    told = telling(french, speech_cache, rng, riddle=2, hesitation_s=0.45, pause_s=1.0)
    result = listen_pcm(told.pcm, french.listener)
    assert len(result.segments) >= 3  # two halves of the question, then the answer
    assert result.trigger is not None
    assert result.trigger.time_s > told.answer_end_s


def test_background_noise(
    french: StudyConfig, speech_cache: SpeechCache, rng: np.random.Generator
) -> None:
    told = telling(french, speech_cache, rng, noise_dbfs=-40.0, voice="fr+f2")
    result = listen_pcm(told.pcm, french.listener)
    assert result.trigger is not None
    assert told.answer_end_s < result.trigger.time_s < told.answer_end_s + 1.0


def test_without_an_answer_only_the_timeout_fires(
    french: StudyConfig, speech_cache: SpeechCache, rng: np.random.Generator
) -> None:
    told = telling(french, speech_cache, rng)
    question_only = told.pcm[: round((told.answer_start_s - 0.3) * SAMPLE_RATE) * 2]
    padded = question_only + bytes(SAMPLE_RATE * 2 * 8)
    assert listen_pcm(padded, french.listener).trigger is None
    short = dataclasses.replace(french.listener, timeout_s=6.0)
    trigger = listen_pcm(padded, short).trigger
    assert trigger is not None
    assert trigger.reason == "timeout"
    assert trigger.time_s == pytest.approx(6.0, abs=0.031)


def test_the_agents_own_sound_never_counts(
    french: StudyConfig, speech_cache: SpeechCache, rng: np.random.Generator
) -> None:
    told = telling(french, speech_cache, rng)
    listener = Listener(french.listener)
    size = listener.frame_bytes
    for start in range(0, len(told.pcm) - size + 1, size):
        assert listener.feed(told.pcm[start : start + size], agent_playing=True) is None
    assert listener.segments == ()
    assert listener.phase == "waiting"
    trigger = listener.react_now()
    assert trigger.reason == "experimenter"
    assert listener.react_now() is trigger


def test_frames_of_the_wrong_size_are_refused() -> None:
    listener = Listener(ListenerConfig(frame_ms=20))
    assert listener.frame_bytes == 640
    with pytest.raises(ExperimentError, match=r"640 bytes .* \(960\)"):
        listener.feed(bytes(960))


def test_listen_command(
    cli: Cli,
    french: StudyConfig,
    speech_cache: SpeechCache,
    rng: np.random.Generator,
    tmp_path: Path,
) -> None:
    from scipy.signal import resample_poly

    told = telling(french, speech_cache, rng, voice="fr+f2")
    samples = np.frombuffer(told.pcm, dtype="<i2") / 32768.0
    wav = tmp_path / "told.wav"
    write_wav(wav, resample_poly(samples, 441, 160), 44100)  # the command resamples to 16 kHz
    result = cli("listen", wav, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert set(data) == {"segments", "trigger_s"}
    assert all(len(segment) == 2 for segment in data["segments"])
    assert told.answer_end_s < data["trigger_s"] < told.answer_end_s + 1.0
    text = cli("listen", wav, "--config", Path(french.path))
    assert "trigger" in text.stdout


def test_listen_command_bad_input(cli: Cli, tmp_path: Path) -> None:
    missing = cli("listen", tmp_path / "absent.wav")
    assert missing.returncode == 2
    assert missing.stderr.strip().endswith("absent.wav: no such audio file")
    garbage = tmp_path / "garbage.wav"
    garbage.write_bytes(b"RIFF not really")
    broken = cli("listen", garbage, "--json")
    assert broken.returncode == 2
    assert broken.stderr.startswith("laughlab: error: ")
    assert len(broken.stderr.strip().splitlines()) == 1
