"""The session state machine: every condition's flow, resume, stray events, the event log."""

from __future__ import annotations

import hashlib

import pytest

from experiment import session
from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.plan import Plan, make_plan


def plan_with(config: StudyConfig, conditions: tuple[str, ...]) -> Plan:
    """Participant 1's plan with its conditions replaced (riddles kept)."""
    plan = make_plan(config, "P01", 1)
    trials = tuple(
        type(trial)(trial.position, condition, trial.riddle)  # type: ignore[arg-type]
        for trial, condition in zip(plan.trials, conditions, strict=True)
    )
    return Plan(plan.participant, plan.number, plan.order, trials)


def answer_all(machine: session.Session, t: float) -> list[session.Action]:
    actions: list[session.Action] = []
    for index, item in enumerate(ITEMS):
        actions += machine.handle(session.Answered(t + index, item, 1 + index % 5))
    return actions + machine.handle(session.Ok(t + 20))


def run_trial(machine: session.Session, t: float) -> list[session.Action]:
    """Carry a trial from its first popup to the questionnaire; every action in order."""
    trace: list[session.Action] = []
    pending: list[session.Event] = [session.Ok(t)]
    while pending:
        event = pending.pop(0)
        actions = machine.handle(event)
        trace += actions
        t += 1
        for action in actions:
            if isinstance(action, session.Say):
                pending.append(session.SpeechFinished(t))
            elif isinstance(action, session.Wait):
                pending.append(session.TimerElapsed(t))
            elif isinstance(action, session.StartListening):
                pending.append(session.Triggered(t, "answer_end", 0.55))
            elif isinstance(action, session.PlayReaction):
                pending.append(session.ReactionFinished(t))
    return trace


def kinds(actions: list[session.Action]) -> list[str]:
    return [type(action).__name__ for action in actions]


@pytest.mark.parametrize("condition", ["SS", "SL", "LS", "LL"])
def test_every_condition_flows_to_its_reaction(french: StudyConfig, condition: str) -> None:
    others = {"SS": ("LS", "SL", "LL"), "SL": ("LS", "SS", "LL"), "LS": ("SS", "LL", "SL")}
    order = (condition, *others.get(condition, ("SS", "LS", "SL")))
    machine = session.Session(french, plan_with(french, order))
    assert kinds(machine.handle(session.Begin(0.0))) == ["ShowMessage"]
    welcome_ok = machine.handle(session.Ok(1.0))
    assert kinds(welcome_ok)[0] == "HideMessage"
    trace = run_trial(machine, 2.0)
    riddle = machine.plan.trials[0].riddle
    reaction = next(a for a in trace if isinstance(a, session.PlayReaction))
    if condition[0] == "S":
        assert isinstance(welcome_ok[1], session.ShowMessage)
        assert welcome_ok[1].text == french.texts.speaks_instruction
        assert kinds(trace) == [
            "HideMessage", "Say", "Wait", "Say", "Wait", "PlayReaction", "ShowQuestionnaire",
        ]  # fmt: skip
        says = [a for a in trace if isinstance(a, session.Say)]
        assert [(a.part, a.text, a.expression) for a in says] == [
            ("question", riddle.question, "polite_smile"),
            ("answer", riddle.answer, "neutral"),
        ]
    else:
        assert welcome_ok[1] == session.ShowRiddle(
            riddle.id, french.texts.listens_instruction, riddle.card, "OK"
        )
        assert kinds(trace) == [
            "HideRiddle", "StartListening", "StopListening", "PlayReaction", "ShowQuestionnaire",
        ]  # fmt: skip
    if condition[1] == "L":
        laugh = french.agent.speaks_laugh if condition[0] == "S" else french.agent.listens_laugh
        digest = hashlib.sha256(laugh.read_bytes()).hexdigest()
        assert reaction == session.PlayReaction("laugh", laugh, None, digest)
    else:
        assert reaction == session.PlayReaction("amused_smile", None, french.agent.smile_s)
    questionnaire = trace[-1]
    assert isinstance(questionnaire, session.ShowQuestionnaire)
    role = "speaks" if condition[0] == "S" else "listens"
    assert [q.text for q in questionnaire.questions] == [i.wording(role) for i in french.items]


def test_a_whole_session_saves_36_answers_then_ends(french: StudyConfig) -> None:
    machine = session.Session(french, make_plan(french, "P01", 1))
    machine.handle(session.Begin(0.0))
    machine.handle(session.Ok(1.0))
    saved: list[session.SaveAnswer] = []
    ends: list[session.Action] = []
    for trial in range(4):
        run_trial(machine, 2.0 + 100 * trial)
        actions = answer_all(machine, 50.0 + 100 * trial)
        saved += [a for a in actions if isinstance(a, session.SaveAnswer)]
        ends = actions
    assert len(saved) == 36
    assert {(a.position, a.item) for a in saved} == {(p, i) for p in range(1, 5) for i in ITEMS}
    assert kinds(ends)[-3:] == ["TrialDone", "ShowMessage", "SessionDone"]
    assert machine.state == "done"


def test_response_times_are_per_item(french: StudyConfig) -> None:
    machine = session.Session(french, plan_with(french, ("LS", "SS", "LL", "SL")))
    machine.handle(session.Begin(0.0))
    machine.handle(session.Ok(1.0))
    run_trial(machine, 2.0)
    shown_at = machine.log[-1].t
    first = machine.handle(session.Answered(shown_at + 3.0, "funny", 4))
    second = machine.handle(session.Answered(shown_at + 4.5, "understood", 5))
    assert first == [session.SaveAnswer(1, "funny", 4, pytest.approx(3.0))]
    assert second == [session.SaveAnswer(1, "understood", 5, pytest.approx(1.5))]


def test_stray_and_invalid_events_are_logged_and_ignored(french: StudyConfig) -> None:
    machine = session.Session(french, plan_with(french, ("LS", "SS", "LL", "SL")))
    assert machine.handle(session.Ok(0.0)) == []  # before Begin
    machine.handle(session.Begin(0.1))
    machine.handle(session.Ok(0.2))
    assert machine.handle(session.Ok(0.3)) != []  # the riddle card's OK
    assert machine.handle(session.Ok(0.4)) == []  # a double click
    assert machine.handle(session.SpeechFinished(0.5)) == []
    machine.handle(session.Triggered(1.0, "timeout"))
    machine.handle(session.ReactionFinished(2.0))
    assert machine.handle(session.Answered(3.0, "funny", 6)) == []
    assert machine.handle(session.Answered(3.0, "nice", 3)) == []
    assert machine.handle(session.Answered(3.0, "funny", True)) == []  # type: ignore[arg-type]
    assert machine.handle(session.Ok(4.0)) == []  # not every item answered yet
    assert machine.state == "questionnaire"
    ignored = [entry for entry in machine.log if entry.kind == "ignored"]
    assert len(ignored) == 7


def test_skip_goes_straight_to_the_questionnaire(french: StudyConfig) -> None:
    machine = session.Session(french, plan_with(french, ("LL", "SS", "LS", "SL")))
    machine.handle(session.Begin(0.0))
    machine.handle(session.Ok(1.0))
    machine.handle(session.Ok(2.0))
    assert kinds(machine.handle(session.Skip(3.0))) == ["StopListening", "ShowQuestionnaire"]


def test_resume_starts_at_the_given_trial(french: StudyConfig) -> None:
    plan = make_plan(french, "P01", 1)
    machine = session.Session(french, plan, start_position=3)
    machine.handle(session.Begin(0.0))
    actions = machine.handle(session.Ok(1.0))
    assert machine.trial == plan.trials[2]
    assert kinds(actions)[1] in ("ShowMessage", "ShowRiddle")
    finished = session.Session(french, plan, start_position=5)
    finished.handle(session.Begin(0.0))
    assert kinds(finished.handle(session.Ok(1.0)))[-2:] == ["ShowMessage", "SessionDone"]


def test_every_step_is_timestamped_in_the_log(french: StudyConfig) -> None:
    machine = session.Session(french, plan_with(french, ("SL", "LS", "SS", "LL")))
    machine.handle(session.Begin(0.0))
    machine.handle(session.Ok(1.0))
    run_trial(machine, 2.0)
    times = [entry.t for entry in machine.log]
    assert times == sorted(times)
    events = [entry for entry in machine.log if entry.kind == "event"]
    actions = [entry for entry in machine.log if entry.kind == "action"]
    assert len(events) == 8
    assert {type(e.what).__name__ for e in actions} >= {"Say", "Wait", "PlayReaction"}
