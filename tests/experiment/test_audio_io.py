"""Live audio through a real PulseAudio null sink: the listener triggers, the agent is ignored."""

from __future__ import annotations

import numpy as np
import pytest

from experiment.config import StudyConfig
from experiment.errors import ExperimentError
from experiment.simulate import Telling, tell_riddle
from experiment.speech import SpeechCache

pytestmark = pytest.mark.usefixtures("null_sink")


def at_48k(telling: Telling) -> np.ndarray:
    from scipy.signal import resample_poly

    return resample_poly(np.frombuffer(telling.pcm, dtype="<i2") / 32768.0, 3, 1)


@pytest.fixture
def told(french: StudyConfig, speech_cache: SpeechCache, rng: np.random.Generator) -> Telling:
    riddle = french.riddles[1]
    return tell_riddle(riddle, cache=speech_cache, voice="fr+f2", rate=165, pause_s=1.2, rng=rng)


def test_the_live_listener_triggers_and_the_reaction_comes_back(
    french: StudyConfig, told: Telling
) -> None:
    from experiment.loopback import run_loopback

    reaction = 0.3 * np.sin(2 * np.pi * 330 * np.arange(24000) / 48000)
    answer = (told.answer_start_s, told.answer_end_s)
    result = run_loopback(at_48k(told), answer, reaction, config=french.listener)
    assert result.trigger is not None
    assert result.trigger.reason == "answer_end"
    assert result.trigger_latency_s is not None
    assert 0 < result.trigger_latency_s < 1.5  # never before the end of the answer
    assert result.reaction_start_s is not None
    assert result.reaction_start_s > result.trigger.time_s


def test_the_agents_own_playback_never_triggers(french: StudyConfig, told: Telling) -> None:
    from experiment.audio_io import AudioInput, AudioOutput
    from experiment.listener import Listener

    microphone, agent = AudioInput("pulse"), AudioOutput("pulse")
    listener = Listener(french.listener)
    heard, loudest = 0, 0
    try:
        agent.play(at_48k(told)[: round((told.answer_end_s + 0.3) * 48000)])
        for frame in microphone.frames(timeout=2.0):
            heard += 1
            loudest = max(loudest, int(np.abs(np.frombuffer(frame, dtype="<i2")).max()))
            assert listener.feed(frame, agent_playing=agent.playing) is None
            if not agent.playing:
                break
        assert agent.wait(timeout=1.0)
    finally:
        microphone.close()
        agent.close()
    assert heard * 0.03 > told.answer_end_s  # the whole riddle went by
    assert loudest > 3000  # and the microphone did hear it
    assert listener.segments == ()


def test_devices_by_name() -> None:
    from experiment.audio_io import find_device, open_microphone

    assert find_device("pulse", "input") >= 0
    assert find_device("", "output") >= 0
    with pytest.raises(
        ExperimentError, match=r"no output device named 'studio monitor' \(there are: .*pulse"
    ):
        find_device("studio monitor", "output")
    microphone, message = open_microphone("headset 3000")
    assert microphone is None
    assert "no input device named 'headset 3000'" in message
    assert "react" in message
