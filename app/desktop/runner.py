"""Drives the experiment's session state machine from the window, frame by frame.

The state machine (:mod:`experiment.session`) decides what happens; :class:`SessionRunner`
carries out its actions — screens, the agent's speech and reactions, timers, the listener, the
database — and sends back the events they produce, stamped with the session clock. Every answer
is committed the moment it is given (``SaveAnswer``), so a crash or an abort loses nothing, and
the same command later resumes at the first unanswered trial. Without a microphone, a
:class:`StandIn` (a recorded participant) can tell the participant's riddles instead.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Protocol

from app.desktop.media import Media, smiling
from app.desktop.performer import Cue, LiveAgent
from app.desktop.questionnaire import QuestionnaireState
from app.desktop.sound import Sound
from app.render.clock import Clock, WallClock
from experiment import session
from experiment.config import Riddle, StudyConfig
from experiment.listener import Listener, TriggerReason
from experiment.plan import Plan
from experiment.storage import StudyDatabase

Screen = session.ShowMessage | session.ShowRiddle | QuestionnaireState | None
"""What the participant sees besides the agent (None: the agent alone)."""


class StandIn(Protocol):
    """Who tells the participant's riddles when no microphone opened: a recorded participant.

    Its recording plays to the room and reaches the listener as the microphone would, so the
    agent reacts at the end of the answer as it would to a live participant.
    """

    instruction: str
    """The riddle card's instruction (it says who will tell the riddle)."""
    caption: str
    """What the participant reads while the recording plays."""

    def tell(self, riddle: Riddle) -> None:
        """Start telling ``riddle`` (the listener is listening)."""

    def stop(self) -> None:
        """The listening is over (the agent's reaction follows)."""


StandInFactory = Callable[[Sound], StandIn]
"""Makes the stand-in for a session whose sound has no microphone (prepares its recordings)."""


@dataclass
class _Playing:
    """The performance under way and the event its end sends."""

    cue: Cue
    finished: Callable[[float], session.Event]


class SessionRunner:
    """One participant's session in the window.

    Parameters
    ----------
    config : StudyConfig
    db : StudyDatabase
        Open; every answer is committed to it at once.
    plan : Plan
    start_position : int
        First trial to run (from :func:`experiment.storage.open_participant`).
    media : Media
        The performances, prepared beforehand.
    sound : Sound
    agent : LiveAgent
    clock : Clock or None
        The session's time: timers and the events' timestamps (default: the wall clock).
    playback : Clock or None
        Seconds into the cue playing (default: its sound's playback position, ``sound.clock``).
    stand_in : StandIn or None
        Tells the participant's riddles (when there is no microphone).
    """

    def __init__(
        self,
        config: StudyConfig,
        db: StudyDatabase,
        plan: Plan,
        *,
        start_position: int,
        media: Media,
        sound: Sound,
        agent: LiveAgent,
        clock: Clock | None = None,
        playback: Clock | None = None,
        stand_in: StandIn | None = None,
    ) -> None:
        self.config, self.db, self.plan, self.media = config, db, plan, media
        self.sound, self.agent, self.stand_in = sound, agent, stand_in
        self.clock: Clock = clock if clock is not None else WallClock()
        self.playback: Clock = playback if playback is not None else sound.clock
        self.telling = False
        self.machine = session.Session(config, plan, start_position=start_position)
        self.session_id = db.start_session(
            plan.participant, kind="desktop", start_position=start_position
        )
        self.screen: Screen = None
        self.finished = False
        self.closed = False
        self.answers_saved = 0
        self._origin = self.clock.now()
        self._timer: float | None = None
        self._playing: _Playing | None = None
        self._listener: Listener | None = None
        self._listening_since = 0.0

    @property
    def t(self) -> float:
        """Session time (s) since this runner started."""
        return self.clock.now() - self._origin

    @property
    def listening(self) -> bool:
        return self._listener is not None

    def begin(self) -> None:
        self.send(session.Begin(self.t))

    def send(self, event: session.Event) -> None:
        """Give the state machine one event and carry out what it asks for."""
        logged = len(self.machine.log)
        for action in self.machine.handle(event):
            self._carry_out(action)
        self.db.log(self.session_id, self.machine.log[logged:])

    def _carry_out(self, action: session.Action) -> None:
        if isinstance(action, session.ShowRiddle) and self.stand_in is not None:
            self.screen = replace(action, instruction=self.stand_in.instruction)
        elif isinstance(action, (session.ShowMessage, session.ShowRiddle)):
            self.screen = action
        elif isinstance(action, (session.HideMessage, session.HideRiddle)):
            self.screen = None
        elif isinstance(action, session.ShowQuestionnaire):
            self.screen = QuestionnaireState(action)
        elif isinstance(action, session.Say):
            speech = self.media.speech[(action.riddle, action.part)]
            self._perform(speech, session.SpeechFinished)
        elif isinstance(action, session.Wait):
            self._timer = self.t + action.seconds
        elif isinstance(action, session.StartListening):
            self._start_listening()
        elif isinstance(action, session.StopListening):
            self._listener = None
            self._stop_telling()
        elif isinstance(action, session.PlayReaction):
            self._perform(self._reaction(action), session.ReactionFinished)
        elif isinstance(action, session.SaveAnswer):
            trial = self.plan.trials[action.position - 1]
            self.db.save_answer(
                self.session_id, self.plan.participant, trial,
                item=action.item, rating=action.rating, rt_s=action.rt_s,
            )  # fmt: skip
            self.answers_saved += 1
        elif isinstance(action, session.TrialDone):
            self.db.finish_trial(self.plan.participant, action.position)
        elif isinstance(action, session.SessionDone):
            self.close(completed=True)

    def _start_listening(self) -> None:
        self._listener = Listener(self.config.listener)
        self._listening_since = self.t
        self.sound.microphone_frames()  # what the room said before listening began
        trial = self.machine.trial
        if self.stand_in is not None and trial is not None:
            self.stand_in.tell(trial.riddle)
            self.telling = True

    def _stop_telling(self) -> None:
        if self.telling and self.stand_in is not None:
            self.stand_in.stop()
        self.telling = False

    def _reaction(self, action: session.PlayReaction) -> Cue:
        if action.kind == "laugh" and action.laugh is not None:
            return self.media.laughs[action.laugh]
        if action.kind == "amused_smile":
            return self.media.amused_smile
        return smiling(action.duration_s or self.config.agent.smile_s, kind="polite")

    def _perform(self, cue: Cue, finished: Callable[[float], session.Event]) -> None:
        self.sound.play(cue.sound)
        self.agent.start(cue)
        self._playing = _Playing(cue, finished)

    def performance_time(self) -> float:
        """Seconds into the current performance (its sound's playback position)."""
        return self.playback.now() if self._playing is not None else 0.0

    def update(self) -> None:
        """Once per frame: timers, the end of a cue, the microphone."""
        now = self.t
        if self._timer is not None and now >= self._timer:
            self._timer = None
            self.send(session.TimerElapsed(now))
        playing = self._playing
        if playing is not None and self.playback.now() >= playing.cue.duration:
            self._playing = None
            self.agent.start(None)
            self.send(playing.finished(now))
        self._listen(now)

    def _listen(self, now: float) -> None:
        frames = self.sound.microphone_frames()
        listener = self._listener
        if listener is None:
            return
        for frame in frames:
            trigger = listener.feed(frame, agent_playing=self.sound.agent_playing)
            if trigger is not None:
                self._triggered(now, trigger.reason, listener)
                return
        if (
            self.sound.microphone is None
            and now - self._listening_since >= listener.config.timeout_s
        ):
            self._triggered(now, "timeout", listener)

    def _triggered(self, now: float, reason: TriggerReason, listener: Listener) -> None:
        trigger = listener.trigger
        latency = None
        if trigger is not None and trigger.speech_end_s is not None:
            latency = trigger.time_s - trigger.speech_end_s
        self.send(session.Triggered(now, reason, latency, listener.segments))

    def react_now(self) -> None:
        """The experimenter's key: the agent reacts now (while it listens)."""
        if self._listener is not None:
            self._listener.react_now()
            self._triggered(self.t, "experimenter", self._listener)

    def skip(self) -> None:
        """The experimenter's key: no reaction, straight to the questionnaire."""
        if self._listener is not None:
            self.send(session.Skip(self.t))

    def answer(self, item: str, rating: int) -> None:
        self.send(session.Answered(self.t, item, rating))

    def ok(self) -> None:
        self.send(session.Ok(self.t))

    def close(self, *, completed: bool) -> None:
        """End the session row (completed: the participant has finished the study)."""
        if self.closed:
            return
        self.closed = True
        self._stop_telling()
        self.finished = completed
        self.db.finish_session(self.session_id, self.plan.participant, completed=completed)
