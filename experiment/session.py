"""The session state machine: events in, actions out, every step timestamped.

Pure and event-driven: no window, no devices, no clock of its own. Whoever drives it (the desktop
screens, the scripted participants of :mod:`experiment.simulate`) turns the actions into pictures
and sound and sends back events stamped with the session clock ``t`` (seconds). The flow::

    welcome ─OK─► for each trial:
      speaks:  instruction ─OK─► say question (polite smile) ─done─► pause ─► say answer ─done─►
               delay ─► react (amused smile or laugh) ─done─► questionnaire ─OK─►
      listens: riddle card ─OK─► hide card, listen ─trigger / react now─► react ─done─►
               questionnaire ─OK─►  (skip: no reaction, straight to the questionnaire)
    ─► goodbye

Events that do not apply in the current state (a second click on OK) are logged and ignored:
a participant must never see a crash.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from experiment.config import StudyConfig
from experiment.design import ITEMS, RATING_MAX, RATING_MIN
from experiment.plan import Plan, Trial

# --- events ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Begin:
    t: float


@dataclass(frozen=True, slots=True)
class Ok:
    """The participant clicked OK (welcome, instruction, riddle card, questionnaire)."""

    t: float


@dataclass(frozen=True, slots=True)
class SpeechFinished:
    t: float


@dataclass(frozen=True, slots=True)
class TimerElapsed:
    t: float


@dataclass(frozen=True, slots=True)
class Triggered:
    """The listener fired (``answer_end`` or ``timeout``) or the experimenter pressed react now.

    ``latency_s`` is the trigger time minus the end of the answer (the end the listener heard
    when live; the true end in a simulation); ``segments`` the speech the listener heard, in
    seconds from the start of listening.
    """

    t: float
    reason: Literal["answer_end", "timeout", "experimenter"] = "answer_end"
    latency_s: float | None = None
    segments: tuple[tuple[float, float], ...] = ()


@dataclass(frozen=True, slots=True)
class Skip:
    """The experimenter skips the listening: no reaction, on to the questionnaire."""

    t: float


@dataclass(frozen=True, slots=True)
class ReactionFinished:
    t: float


@dataclass(frozen=True, slots=True)
class Answered:
    """The participant chose ``rating`` (1–5) for questionnaire item ``item``."""

    t: float
    item: str
    rating: int


Event = Begin | Ok | SpeechFinished | TimerElapsed | Triggered | Skip | ReactionFinished | Answered

# --- actions --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ShowMessage:
    """A popup with an OK button (``kind``: welcome, instruction) or the final goodbye."""

    kind: Literal["welcome", "instruction", "goodbye"]
    text: str
    ok: str | None


@dataclass(frozen=True, slots=True)
class HideMessage:
    pass


@dataclass(frozen=True, slots=True)
class Say:
    """The agent says one part of a riddle, with a facial expression while it speaks."""

    text: str
    part: Literal["question", "answer"]
    riddle: str
    expression: Literal["polite_smile", "neutral"]


@dataclass(frozen=True, slots=True)
class Wait:
    """Send :class:`TimerElapsed` after ``seconds`` (the agent idles meanwhile)."""

    seconds: float
    why: Literal["riddle_pause", "reaction_delay"]


@dataclass(frozen=True, slots=True)
class ShowRiddle:
    """The riddle card the participant will tell: instruction, two lines, OK."""

    riddle: str
    instruction: str
    lines: tuple[str, str]
    ok: str


@dataclass(frozen=True, slots=True)
class HideRiddle:
    pass


@dataclass(frozen=True, slots=True)
class StartListening:
    """Listen attentively and run the listener trigger (timeout in seconds)."""

    timeout_s: float


@dataclass(frozen=True, slots=True)
class StopListening:
    pass


@dataclass(frozen=True, slots=True)
class PlayReaction:
    """The agent's reaction: a laugh (``laugh`` is its request file or recording, ``laugh_sha256``
    its content's digest, logged with the trial) or an amused smile."""

    kind: Literal["laugh", "amused_smile", "polite_smile"]
    laugh: Path | None
    duration_s: float | None
    laugh_sha256: str | None = None


@dataclass(frozen=True, slots=True)
class Question:
    key: str
    text: str
    labels: tuple[str, str, str, str, str]


@dataclass(frozen=True, slots=True)
class ShowQuestionnaire:
    position: int
    title: str
    questions: tuple[Question, ...]
    ok: str


@dataclass(frozen=True, slots=True)
class SaveAnswer:
    """Store this answer now (durably, before anything else happens)."""

    position: int
    item: str
    rating: int
    rt_s: float


@dataclass(frozen=True, slots=True)
class TrialDone:
    position: int


@dataclass(frozen=True, slots=True)
class SessionDone:
    pass


Action = (
    ShowMessage
    | HideMessage
    | Say
    | Wait
    | ShowRiddle
    | HideRiddle
    | StartListening
    | StopListening
    | PlayReaction
    | ShowQuestionnaire
    | SaveAnswer
    | TrialDone
    | SessionDone
)

State = Literal[
    "start",
    "welcome",
    "instruction",
    "question",
    "riddle_pause",
    "answer",
    "reaction_delay",
    "riddle_card",
    "listening",
    "reaction",
    "questionnaire",
    "done",
]


@dataclass(frozen=True, slots=True)
class LogEntry:
    """One step of the session: the time, the state it happened in, and what happened."""

    t: float
    state: str
    kind: Literal["event", "action", "ignored"]
    what: object


@dataclass
class Session:
    """One participant's session, from ``start_position`` (1 unless resuming) to the end.

    Parameters
    ----------
    config : StudyConfig
    plan : Plan
        The participant's trials.
    start_position : int
        The first trial to run (resume at the first unanswered trial).
    """

    config: StudyConfig
    plan: Plan
    start_position: int = 1
    state: State = "start"
    log: list[LogEntry] = field(default_factory=list)
    _index: int = 0
    _shown_at: float = 0.0
    _answers: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._index = self.start_position - 1

    @property
    def trial(self) -> Trial | None:
        """The current trial (None before the first and after the last)."""
        if self.state in ("start", "welcome", "done") or self._index >= len(self.plan.trials):
            return None
        return self.plan.trials[self._index]

    @property
    def answers(self) -> dict[str, int]:
        """The answers given so far in the current questionnaire."""
        return dict(self._answers)

    def handle(self, event: Event) -> list[Action]:
        """Take one event, return the actions to carry out, in order."""
        before = self.state
        actions = self._dispatch(event)
        if actions is None:
            self.log.append(LogEntry(event.t, before, "ignored", event))
            return []
        self.log.append(LogEntry(event.t, before, "event", event))
        self.log.extend(LogEntry(event.t, self.state, "action", action) for action in actions)
        return actions

    def _dispatch(self, event: Event) -> list[Action] | None:
        state = self.state
        if isinstance(event, Begin) and state == "start":
            return self._go(
                "welcome", ShowMessage("welcome", self.config.texts.welcome, self.config.texts.ok)
            )
        if isinstance(event, Ok):
            return self._ok(event)
        if isinstance(event, SpeechFinished):
            return self._speech_finished()
        if isinstance(event, TimerElapsed):
            return self._timer_elapsed()
        if isinstance(event, (Triggered, Skip)) and state == "listening":
            after = (
                self._reaction() if isinstance(event, Triggered) else self._questionnaire(event.t)
            )
            return [StopListening(), *after]
        if isinstance(event, ReactionFinished) and state == "reaction":
            return self._questionnaire(event.t)
        if isinstance(event, Answered) and state == "questionnaire":
            return self._answer(event)
        return None

    def _go(self, state: State, *actions: Action) -> list[Action]:
        self.state = state
        return list(actions)

    def _current(self) -> Trial:
        return self.plan.trials[self._index]

    def _ok(self, event: Ok) -> list[Action] | None:
        texts = self.config.texts
        if self.state == "welcome":
            return [HideMessage(), *self._begin_trial()]
        if self.state == "instruction":
            riddle = self._current().riddle
            return self._go(
                "question",
                HideMessage(),
                Say(riddle.question, "question", riddle.id, "polite_smile"),
            )
        if self.state == "riddle_card":
            return self._go(
                "listening", HideRiddle(), StartListening(self.config.listener.timeout_s)
            )
        if self.state == "questionnaire" and set(self._answers) == set(ITEMS):
            position = self._current().position
            self._index += 1
            if self._index < len(self.plan.trials):
                return [TrialDone(position), *self._begin_trial()]
            return self._go(
                "done",
                TrialDone(position),
                ShowMessage("goodbye", texts.goodbye, None),
                SessionDone(),
            )
        return None

    def _begin_trial(self) -> list[Action]:
        if self._index >= len(self.plan.trials):  # resumed after the last trial
            return self._go(
                "done", ShowMessage("goodbye", self.config.texts.goodbye, None), SessionDone()
            )
        trial, texts = self._current(), self.config.texts
        self._answers = {}
        if trial.role == "speaks":
            return self._go(
                "instruction", ShowMessage("instruction", texts.speaks_instruction, texts.ok)
            )
        riddle = trial.riddle
        return self._go(
            "riddle_card", ShowRiddle(riddle.id, texts.listens_instruction, riddle.card, texts.ok)
        )

    def _speech_finished(self) -> list[Action] | None:
        agent = self.config.agent
        if self.state == "question":
            return self._go("riddle_pause", Wait(agent.riddle_pause_s, "riddle_pause"))
        if self.state == "answer":
            return self._go("reaction_delay", Wait(agent.reaction_delay_s, "reaction_delay"))
        return None

    def _timer_elapsed(self) -> list[Action] | None:
        if self.state == "riddle_pause":
            riddle = self._current().riddle
            return self._go("answer", Say(riddle.answer, "answer", riddle.id, "neutral"))
        if self.state == "reaction_delay":
            return self._reaction()
        return None

    def _reaction(self) -> list[Action]:
        trial, agent = self._current(), self.config.agent
        if trial.expression == "laughs":
            speaks = trial.role == "speaks"
            laugh = agent.speaks_laugh if speaks else agent.listens_laugh
            digest = agent.speaks_laugh_sha256 if speaks else agent.listens_laugh_sha256
            return self._go("reaction", PlayReaction("laugh", laugh, None, digest))
        return self._go("reaction", PlayReaction("amused_smile", None, agent.smile_s))

    def _questionnaire(self, t: float) -> list[Action]:
        trial = self._current()
        self._shown_at = t
        questions = tuple(
            Question(item.key, item.wording(trial.role), item.labels) for item in self.config.items
        )
        texts = self.config.texts
        return self._go(
            "questionnaire",
            ShowQuestionnaire(trial.position, texts.questionnaire_title, questions, texts.ok),
        )

    def _answer(self, event: Answered) -> list[Action] | None:
        valid_rating = not isinstance(event.rating, bool) and isinstance(event.rating, int)
        if (
            event.item not in ITEMS
            or not valid_rating
            or not RATING_MIN <= event.rating <= RATING_MAX
        ):
            return None
        self._answers[event.item] = event.rating
        # Time since the questionnaire appeared or since the previous answer, whichever is later.
        rt = max(0.0, event.t - self._shown_at)
        self._shown_at = max(self._shown_at, event.t)
        return [SaveAnswer(self._current().position, event.item, event.rating, rt)]
