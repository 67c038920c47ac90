"""One clock protocol in the desktop: the session's time and the cue's playback are injected.

The runner reads two :class:`~app.render.clock.Clock` objects: the session clock (timers,
timestamps) and the playback clock (seconds into the cue: in the app the sound's playback
position). Here both are set by hand, so a cue ends and a timer fires exactly when the clocks
say so, with no wall time passing.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from app.agent.model import build_agent
from app.desktop.media import Media, smiling
from app.desktop.performer import LiveAgent
from app.desktop.runner import SessionRunner
from app.desktop.sound import PlaybackClock, RecordedMicrophone, Sound
from app.render.clock import Clock
from experiment import session
from experiment.config import StudyConfig
from experiment.storage import StudyDatabase, open_participant

CUE_S = 1.0


class SetClock:
    """A clock whose time the test sets."""

    def __init__(self) -> None:
        self.t = 0.0

    def now(self) -> float:
        return self.t


@pytest.fixture
def sound() -> Iterator[Sound]:
    sound = Sound(sample_rate=48000, frame_ms=30)  # devices may be missing: the session goes on
    try:
        yield sound
    finally:
        sound.close()


def _media(config: StudyConfig) -> Media:
    cue = smiling(CUE_S, kind="polite")
    speech = {(r.id, part): cue for r in config.riddles for part in ("question", "answer")}
    agent = config.agent
    return Media(speech, {agent.speaks_laugh: cue, agent.listens_laugh: cue}, cue)


def test_the_sound_is_a_clock(sound: Sound) -> None:
    clock: Clock = sound.clock
    assert isinstance(clock, PlaybackClock)
    sound.play(None)
    assert 0.0 <= clock.now() < 0.5


def test_a_recorded_microphone_is_heard_at_the_pace_of_its_clock() -> None:
    pcm = bytes(range(256)) * 60  # 0.48 s of 16 kHz int16: sixteen frames of 30 ms
    clock = SetClock()
    microphone = RecordedMicrophone(pcm, frame_ms=30, clock=clock)
    heard = []
    for seconds in (0.0, 0.1, 0.25, 1.0):
        clock.t = seconds
        heard.append(list(microphone.frames(timeout=0.0)))
    assert [len(frames) for frames in heard] == [0, 3, 5, 25]  # frames ended by 0.1, 0.25, 1 s
    given = b"".join(b"".join(frames) for frames in heard)
    assert given[: len(pcm)] == pcm
    assert given[len(pcm) :] == bytes(len(given) - len(pcm))  # then a quiet room


def test_cues_and_timers_follow_the_injected_clocks(
    quick_config: StudyConfig, sound: Sound, tmp_path: Path
) -> None:
    db = StudyDatabase(tmp_path / "study.db", study=quick_config.name)
    plan, start = open_participant(db, quick_config, "P01")
    wall, playback = SetClock(), SetClock()
    runner = SessionRunner(
        quick_config, db, plan, start_position=start, media=_media(quick_config),
        sound=sound, agent=LiveAgent(build_agent()), clock=wall, playback=playback,
    )  # fmt: skip
    try:
        runner.begin()
        runner.ok()  # welcome
        assert plan.trials[0].role == "speaks"
        runner.ok()  # instruction: the agent says the riddle's question
        assert runner.machine.state == "question"
        playback.t = 0.4
        assert runner.performance_time() == 0.4
        playback.t = CUE_S - 0.01
        runner.update()
        assert runner.machine.state == "question"
        playback.t = CUE_S
        runner.update()  # the question's cue has ended on the playback clock
        assert runner.machine.state == "riddle_pause"
        assert runner.performance_time() == 0.0
        playback.t = 0.0  # as the sound's position is when its next sound starts
        pause = quick_config.agent.riddle_pause_s
        wall.t = pause - 0.01
        runner.update()
        assert runner.machine.state == "riddle_pause"
        wall.t = pause
        runner.update()  # the pause has elapsed on the session clock
        assert runner.machine.state == "answer"
        said = [e.what for e in runner.machine.log if isinstance(e.what, session.Say)]
        assert [s.part for s in said] == ["question", "answer"]
    finally:
        runner.close(completed=False)
        db.close()
