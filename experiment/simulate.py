"""Scripted participants: the real session state machine, the real listener, simulated people.

Each scripted participant has an espeak-ng voice (``[simulation] voices``, one per participant in
turn), a speaking rate and answering habits drawn from :mod:`experiment.response_model`. When the
agent listens, the participant "tells" the riddle: espeak-ng speaks the question (sometimes with a
short hesitation inside it), a pause of 0.9–2 s follows, then the answer, with room noise under
it; the recording goes through the same :class:`~experiment.listener.Listener` as live audio,
frame by frame, faster than real time unless ``realtime``. Answers are committed one by one, so
a run killed at any moment resumes where it stopped, with the same answers (every random draw
is seeded by the seed, the participant number and the trial position).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from experiment import session
from experiment.config import Riddle, StudyConfig
from experiment.listener import SAMPLE_RATE, Listener, to_listener_pcm
from experiment.plan import Plan
from experiment.response_model import Rater, ResponseModel
from experiment.speech import SpeechCache, riddle_speech, speech_bounds
from experiment.storage import StudyDatabase, open_participant

READING_S = (1.5, 4.0)
"""Seconds a scripted participant takes to read a message or riddle card before clicking OK."""


@dataclass(frozen=True, slots=True)
class Telling:
    """A riddle as told by a participant: 16 kHz int16 PCM and where the answer truly ends."""

    pcm: bytes
    answer_start_s: float
    answer_end_s: float


def tell_riddle(
    riddle: Riddle,
    *,
    cache: SpeechCache,
    voice: str,
    rate: int,
    pause_s: float,
    lead_s: float = 0.6,
    hesitation_s: float = 0.0,
    noise_dbfs: float = -55.0,
    rng: np.random.Generator,
) -> Telling:
    """Record a participant telling ``riddle``: lead silence, question, pause, answer, 3 s tail.

    ``hesitation_s`` > 0 splits the question at its middle word boundary with that much silence.
    """
    words = riddle.question.split()
    halves = [riddle.question]
    if hesitation_s > 0 and len(words) >= 4:
        middle = len(words) // 2
        halves = [" ".join(words[:middle]), " ".join(words[middle:])]
    parts: list[np.ndarray] = [np.zeros(round(lead_s * SAMPLE_RATE))]
    for index, text in enumerate(halves):
        parts.append(_spoken(cache, text, voice, rate))
        if index + 1 < len(halves):
            parts.append(np.zeros(round(hesitation_s * SAMPLE_RATE)))
    parts.append(np.zeros(round(pause_s * SAMPLE_RATE)))
    answer = _spoken(cache, riddle.answer, voice, rate)
    answer_at = sum(len(p) for p in parts) / SAMPLE_RATE
    bounds = speech_bounds(answer, SAMPLE_RATE)
    parts += [answer, np.zeros(3 * SAMPLE_RATE)]
    samples = np.concatenate(parts)
    samples += rng.normal(0.0, 10 ** (noise_dbfs / 20), len(samples))
    pcm = to_listener_pcm(samples, SAMPLE_RATE)
    return Telling(pcm, answer_at + bounds[0], answer_at + bounds[1])


def _spoken(cache: SpeechCache, text: str, voice: str, rate: int) -> np.ndarray:
    from synthesis.audio import resample

    speech = cache.speak(text, voice=voice, rate=rate, pitch=50)
    return resample(speech.samples, speech.sample_rate, SAMPLE_RATE, dtype=np.float64)


class _Clock:
    """The session clock: virtual seconds, optionally kept in step with the wall clock."""

    def __init__(self, *, realtime: bool) -> None:
        self.t, self.realtime = 0.0, realtime
        self._origin = time.perf_counter()

    def advance(self, seconds: float) -> float:
        self.t += seconds
        if self.realtime:
            delay = self._origin + self.t - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
        return self.t


@dataclass
class ScriptedParticipant:
    """Carries out a session's actions as a participant would and returns the next events."""

    config: StudyConfig
    plan: Plan
    cache: SpeechCache
    seed: int
    clock: _Clock
    latencies: list[float] = field(default_factory=list)

    def rng(self, *key: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, self.plan.number, *key])

    @property
    def voice(self) -> str:
        voices = self.config.simulation.voices
        return voices[(self.plan.number - 1) % len(voices)]

    def respond(self, action: session.Action, trial_position: int) -> list[session.Event]:
        rng = self.rng(trial_position, _action_code(action))
        if isinstance(action, (session.ShowMessage, session.ShowRiddle)):
            if isinstance(action, session.ShowMessage) and action.ok is None:
                return []
            return [session.Ok(self.clock.advance(rng.uniform(*READING_S)))]
        if isinstance(action, session.Say):
            riddle = self.config.riddle(action.riddle)
            speech = riddle_speech(riddle, action.part, voice=self.config.voice, cache=self.cache)
            return [session.SpeechFinished(self.clock.advance(speech.duration_s))]
        if isinstance(action, session.Wait):
            return [session.TimerElapsed(self.clock.advance(action.seconds))]
        if isinstance(action, session.StartListening):
            return [self.listen(trial_position, rng)]
        if isinstance(action, session.PlayReaction):
            return [session.ReactionFinished(self.clock.advance(_reaction_seconds(action)))]
        if isinstance(action, session.ShowQuestionnaire):
            return self.answer(action, trial_position, rng)
        return []

    def listen(self, position: int, rng: np.random.Generator) -> session.Triggered:
        """Tell the riddle into the real listener; the event it fires (or its timeout)."""
        trial = self.plan.trials[position - 1]
        simulation = self.config.simulation
        telling = tell_riddle(
            trial.riddle,
            cache=self.cache,
            voice=self.voice,
            rate=round(rng.uniform(*simulation.rate_range)),
            pause_s=float(rng.uniform(*simulation.pause_range_s)),
            lead_s=float(rng.uniform(0.3, 1.0)),
            hesitation_s=float(rng.uniform(0.2, 0.45)) if rng.random() < 0.3 else 0.0,
            noise_dbfs=simulation.noise_dbfs,
            rng=rng,
        )
        listener = Listener(self.config.listener)
        started, size = self.clock.t, listener.frame_bytes
        silence = bytes(size)
        trigger = None
        offset = 0
        while trigger is None:
            frame = (
                telling.pcm[offset : offset + size]
                if offset + size <= len(telling.pcm)
                else silence
            )
            offset += size
            trigger = listener.feed(frame)
            self.clock.advance(listener.frame_s)
        latency = trigger.time_s - telling.answer_end_s
        self.latencies.append(latency)
        return session.Triggered(
            started + trigger.time_s, trigger.reason, latency, listener.segments
        )

    def answer(
        self, action: session.ShowQuestionnaire, position: int, rng: np.random.Generator
    ) -> list[session.Event]:
        trial = self.plan.trials[position - 1]
        rater = Rater.draw(ResponseModel(), self.rng(0))
        events: list[session.Event] = []
        for question in action.questions:
            rating = rater.rate(
                rng, item=question.key, condition=trial.condition, position=position
            )
            events.append(
                session.Answered(self.clock.advance(rater.response_time(rng)), question.key, rating)
            )
        events.append(session.Ok(self.clock.advance(rng.uniform(0.5, 1.5))))
        return events


def _action_code(action: session.Action) -> int:
    return sum(type(action).__name__.encode())


def _reaction_seconds(action: session.PlayReaction) -> float:
    if action.duration_s is not None:
        return action.duration_s
    from synthesis.io import RECORDING_SUFFIXES, read_request

    assert action.laugh is not None
    if action.laugh.suffix.lower() in RECORDING_SUFFIXES:  # a recorded laugh lasts as it sounds
        from synthesis.audio import read_audio

        samples, rate = read_audio(action.laugh)
        return samples.size / rate
    return read_request(action.laugh).duration


@dataclass(frozen=True, slots=True)
class SessionSummary:
    """What one scripted session did."""

    participant: str
    start_position: int
    answers: int
    latencies: tuple[float, ...]


def simulate_session(
    config: StudyConfig,
    db: StudyDatabase,
    participant: str,
    *,
    cache: SpeechCache,
    seed: int = 0,
    realtime: bool = False,
) -> SessionSummary:
    """Run one scripted participant through the real session, resuming where they stopped."""
    plan, start = open_participant(db, config, participant)
    machine = session.Session(config, plan, start_position=start)
    session_id = db.start_session(participant, kind="simulate", start_position=start)
    actor = ScriptedParticipant(config, plan, cache, seed, _Clock(realtime=realtime))
    pending: deque[session.Event] = deque([session.Begin(0.0)])
    answers = 0
    while pending:
        logged = len(machine.log)
        position = machine.trial.position if machine.trial else 0
        for action in machine.handle(pending.popleft()):
            answers += _store(db, session_id, machine, action)
            pending.extend(
                actor.respond(action, machine.trial.position if machine.trial else position)
            )
        db.log(session_id, machine.log[logged:])
    db.finish_session(session_id, participant, completed=machine.state == "done")
    return SessionSummary(participant, start, answers, tuple(actor.latencies))


def _store(
    db: StudyDatabase, session_id: int, machine: session.Session, action: session.Action
) -> int:
    """Carry out the storage actions; 1 when an answer was committed."""
    participant = machine.plan.participant
    if isinstance(action, session.SaveAnswer):
        trial = machine.plan.trials[action.position - 1]
        db.save_answer(
            session_id, participant, trial, item=action.item, rating=action.rating, rt_s=action.rt_s
        )
        return 1
    if isinstance(action, session.TrialDone):
        db.finish_trial(participant, action.position)
    return 0


def simulate_study(
    config: StudyConfig,
    db: StudyDatabase,
    participants: int,
    *,
    cache: SpeechCache,
    seed: int = 0,
    realtime: bool = False,
    progress: Callable[[SessionSummary], None] | None = None,
) -> list[SessionSummary]:
    """Run scripted participants ``sim-001`` … until ``participants`` have finished.

    Participants already finished in ``db`` are skipped; an interrupted one resumes.
    """
    summaries = []
    for number in range(1, participants + 1):
        participant = f"sim-{number:03d}"
        record = db.participant(participant)
        if record is not None and record.finished:
            continue
        summary = simulate_session(
            config, db, participant, cache=cache, seed=seed, realtime=realtime
        )
        summaries.append(summary)
        if progress is not None:
            progress(summary)
    return summaries
