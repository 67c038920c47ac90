"""Participants and who runs them: the lease that lets one session at a time hold a
participant (taken over from a crashed holder), the stored participant record, the next free
number, where a returning participant resumes, answers set aside, the design check, and
:func:`open_participant`, which registers or resumes a participant in one transaction."""

from __future__ import annotations

import os
import socket
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.plan import Plan, Trial, check_participant_id
from experiment.storage.connection import now_iso
from experiment.storage.processes import _boot_id, _process_start

if TYPE_CHECKING:
    from experiment.storage.database import StudyDatabase

LEASE_STALE_S = 900.0
"""A lease held from another computer is taken over after this long without a write."""


@dataclass(frozen=True, slots=True)
class Lease:
    """Who runs a participant's session: a token, the computer, its boot and the process."""

    participant: str
    token: str
    host: str
    boot: str
    pid: int
    pid_start: str
    session: int | None
    acquired_at: str
    renewed_at: float

    def alive(self) -> bool:
        """Whether the holder may still be running (a crashed holder's lease can be taken)."""
        if self.host == socket.gethostname():
            if self.boot != _boot_id():
                return False  # the computer restarted since
            return _process_start(self.pid) == self.pid_start
        return time.time() - self.renewed_at < LEASE_STALE_S

    def describe(self) -> str:
        """Where the holder runs, in words."""
        since = self.acquired_at[11:19]
        if self.host == socket.gethostname():
            return f"process {self.pid} on this computer, since {since} UTC"
        minutes = max(0, round((time.time() - self.renewed_at) / 60))
        return (
            f"on computer {self.host!r}, since {since} UTC, last write {minutes} min ago;"
            f" a session silent for {LEASE_STALE_S / 60:.0f} min is taken over"
        )


def _my_lease(participant: str, token: str) -> tuple[object, ...]:
    pid = os.getpid()
    return (
        participant, token, socket.gethostname(), _boot_id(), pid,
        _process_start(pid) or "", None, now_iso(), time.time(),
    )  # fmt: skip


@dataclass(frozen=True, slots=True)
class ParticipantRecord:
    """A participant as stored: number, order, planned conditions and riddles, finished or not."""

    id: str
    number: int
    order: int
    conditions: tuple[str, ...]
    riddles: tuple[str, ...]
    finished: bool


# --- statements used inside transactions ---------------------------------------------------------


def _participant(c: sqlite3.Connection, participant: str) -> ParticipantRecord | None:
    row = c.execute(
        "SELECT number, order_number, finished_at FROM participants WHERE id = ?", (participant,)
    ).fetchone()
    if row is None:
        return None
    trials = c.execute(
        "SELECT condition, riddle FROM trials WHERE participant = ? ORDER BY position",
        (participant,),
    ).fetchall()
    return ParticipantRecord(
        id=participant,
        number=row[0],
        order=row[1],
        conditions=tuple(t[0] for t in trials),
        riddles=tuple(t[1] for t in trials),
        finished=row[2] is not None,
    )


def _next_number(c: sqlite3.Connection) -> int:
    return int(c.execute("SELECT MAX(number) FROM participants").fetchone()[0] or 0) + 1


def _resume_position(c: sqlite3.Connection, participant: str) -> int:
    counts = dict(
        c.execute(
            "SELECT position, COUNT(*) FROM answers WHERE participant = ? GROUP BY position",
            (participant,),
        ).fetchall()
    )
    for position in range(1, 5):
        if counts.get(position, 0) < len(ITEMS):
            return position
    return 5


def _set_aside(c: sqlite3.Connection, participant: str, position: int | None = None) -> int:
    """Move answers (all of the participant's, or one trial's) to ``answers_redone``."""
    where = "participant = ?" + ("" if position is None else " AND position = ?")
    values: tuple[object, ...] = (participant,) if position is None else (participant, position)
    moved = c.execute(
        "INSERT INTO answers_redone SELECT participant, position, item, rating, rt_s,"
        f" answered_at, session, ? FROM answers WHERE {where}",
        (now_iso(), *values),
    ).rowcount
    c.execute(f"DELETE FROM answers WHERE {where}", values)
    c.execute(f"UPDATE trials SET finished_at = NULL WHERE {where}", values)
    if position is None:
        c.execute("UPDATE participants SET finished_at = NULL WHERE id = ?", (participant,))
    return moved


def design_problem_in(c: sqlite3.Connection, path: Path, config: StudyConfig) -> str | None:
    """Why sessions of ``config`` in the database open as ``c`` would be refused for its
    design (None: they would not)."""
    from experiment.fingerprint import design_changes

    row = c.execute("SELECT value FROM meta WHERE key = 'design'").fetchone()
    participants = int(c.execute("SELECT COUNT(*) FROM participants").fetchone()[0])
    if participants == 0:
        return None
    if row is None:  # started by an older laughlab: the stored riddles must still exist
        known = {riddle.id for riddle in config.riddles}
        used = sorted({r[0] for r in c.execute("SELECT DISTINCT riddle FROM trials")} - known)
        if not used:
            return None
        changes = [f"riddle {riddle!r} removed" for riddle in used]
    else:
        changes = design_changes(row[0], config)
        if not changes:
            return None
    shown = ", ".join(changes[:4]) + (f" and {len(changes) - 4} more" if len(changes) > 4 else "")
    return (
        f"{path}: the study's design changed since its {participants} participant(s) started"
        f" ({shown}); answers under two designs must not share a database: undo the change, or"
        " give the study a new name ([study] name) and a new database"
    )


def open_participant(
    db: StudyDatabase, config: StudyConfig, participant: str, *, redo: bool = False
) -> tuple[Plan, int]:
    """Find or register a participant and take their session; their plan and start position.

    One transaction: the design is checked (and stored with the first participant), the
    participant's lease is taken (refused while another live session holds it), and a new
    participant gets the next free number and its order; a returning one keeps the stored
    order and riddles and resumes at the first unanswered trial, whose partial answers are set
    aside. A finished participant is refused unless ``redo``, which sets their answers aside
    and starts again at trial 1.
    """
    from experiment.fingerprint import design_json
    from experiment.plan import make_plan

    check_participant_id(participant)
    design = design_json(config)

    def work(c: sqlite3.Connection) -> tuple[Plan, int]:
        problem = design_problem_in(c, db.path, config)
        if problem is not None:
            raise ExperimentError(problem)
        c.execute("INSERT OR REPLACE INTO meta VALUES ('design', ?)", (design,))
        record = _participant(c, participant)
        if record is not None and record.finished and not redo:
            raise ExperimentError(
                f"{db.path}: participant {participant!r} has finished the study"
                " (ask for a redo to run them again)"
            )
        db._claim(c, participant)
        if record is None:
            plan = make_plan(config, participant, _next_number(c))
            c.execute(
                "INSERT INTO participants VALUES (?, ?, ?, ?, NULL)",
                (plan.participant, plan.number, plan.order, now_iso()),
            )
            c.executemany(
                "INSERT INTO trials VALUES (?, ?, ?, ?, NULL)",
                [(plan.participant, t.position, t.condition, t.riddle.id) for t in plan.trials],
            )
            return plan, 1
        if redo:
            _set_aside(c, participant)
        trials = tuple(
            Trial(position, condition, config.riddle(riddle))  # type: ignore[arg-type]
            for position, (condition, riddle) in enumerate(
                zip(record.conditions, record.riddles, strict=True), start=1
            )
        )
        start = _resume_position(c, participant)
        if start <= len(trials):
            _set_aside(c, participant, start)  # a trial's answers all come from one session
        return Plan(participant, record.number, record.order, trials), start

    return db._write(work)
