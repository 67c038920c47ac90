"""The study database: one SQLite file per study, every answer committed the moment it is given.

This module is the one storage layer: everything laughlab writes to a study database goes
through :meth:`StudyDatabase._write`, one transaction (``BEGIN IMMEDIATE`` … ``COMMIT``) that
waits for another program's lock (SQLite's busy timeout) and runs again while the lock stays,
for up to ``timeout_s`` seconds; only then does it give up, with one clear message.

Guarantees (``docs/running-a-session.md`` says the same for experimenters):

- WAL journal with ``synchronous=FULL``: a committed answer survives a crash or a power cut.
  After every trial the WAL is checkpointed, so the main file alone holds every finished trial.
- A participant runs in one session at a time: :func:`open_participant` takes the
  participant's row of ``leases`` (this program, its process and computer) in the same
  transaction that registers or resumes them, and every later write of the session checks it.
  A second session is refused while the holder runs; a crashed holder's lease (its process is
  gone, or, from another computer, silent for :data:`LEASE_STALE_S`) is taken over by the
  resume. A resumed trial's partial answers are set aside, so each trial's answers come from
  one session.
- A new participant's number is the next free one, taken in the registering transaction
  (``participants.number`` is UNIQUE), so concurrent registrations never share a number.
- The design (riddles, orders, items; :mod:`experiment.fingerprint`) is stored with the first
  participant; a session under a changed design is refused, naming the change.
- A new file is created complete (schema written, then linked into place) and readable and
  writable by its owner only (0600); an existing file keeps the experimenter's permissions, and
  a write-protected one (no write permission) is refused, never written to. An empty file is
  refused rather than taken for a new study.

Tables: ``participants``, ``trials`` (the plan, stored when a participant first starts, so a
resumed session keeps its order), ``sessions``, ``answers`` (one row per participant, position
and item), ``answers_redone`` (answers set aside: a finished participant run again, or a
partial trial resumed), ``events`` (the timestamped session log) and ``leases`` (who runs a
participant now). The view ``responses`` has the tidy columns of the analysis.
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import secrets
import shutil
import socket
import sqlite3
import stat
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, is_dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import TypeVar

from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.plan import Plan, Trial, check_participant_id
from experiment.session import LogEntry

_T = TypeVar("_T")

SCHEMA_VERSION = 2
"""2 added ``leases`` and the UNIQUE participant number; a version-1 database is upgraded."""
LEASE_STALE_S = 900.0
"""A lease held from another computer is taken over after this long without a write."""
SQLITE_MAGIC = b"SQLite format 3\x00"
TIDY_COLUMNS = (
    "participant", "condition", "item", "rating",
    "order", "position", "role", "expression", "riddle", "rt_s", "answered_at",
)  # fmt: skip
"""Columns of the ``responses`` view and of the exported CSV, in this order."""

_TABLES = (
    "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
    """CREATE TABLE IF NOT EXISTS participants (
    id TEXT PRIMARY KEY, number INTEGER NOT NULL, order_number INTEGER NOT NULL,
    created_at TEXT NOT NULL, finished_at TEXT)""",
    """CREATE TABLE IF NOT EXISTS trials (
    participant TEXT NOT NULL REFERENCES participants(id), position INTEGER NOT NULL,
    condition TEXT NOT NULL CHECK (condition IN ('SS', 'SL', 'LS', 'LL')), riddle TEXT NOT NULL,
    finished_at TEXT, PRIMARY KEY (participant, position))""",
    """CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY, participant TEXT NOT NULL REFERENCES participants(id),
    kind TEXT NOT NULL, start_position INTEGER NOT NULL, started_at TEXT NOT NULL,
    ended_at TEXT)""",
    """CREATE TABLE IF NOT EXISTS answers (
    participant TEXT NOT NULL, position INTEGER NOT NULL, item TEXT NOT NULL,
    item_index INTEGER NOT NULL, rating INTEGER NOT NULL CHECK (rating BETWEEN 1 AND 5),
    rt_s REAL NOT NULL, answered_at TEXT NOT NULL, session INTEGER NOT NULL,
    PRIMARY KEY (participant, position, item),
    FOREIGN KEY (participant, position) REFERENCES trials(participant, position))""",
    """CREATE TABLE IF NOT EXISTS answers_redone (
    participant TEXT NOT NULL, position INTEGER NOT NULL, item TEXT NOT NULL,
    rating INTEGER NOT NULL, rt_s REAL NOT NULL, answered_at TEXT NOT NULL,
    session INTEGER NOT NULL, set_aside_at TEXT NOT NULL)""",
    """CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY, session INTEGER NOT NULL REFERENCES sessions(id), t_s REAL NOT NULL,
    state TEXT NOT NULL, kind TEXT NOT NULL, what TEXT NOT NULL, detail TEXT NOT NULL)""",
    """CREATE TABLE IF NOT EXISTS leases (
    participant TEXT PRIMARY KEY, token TEXT NOT NULL, host TEXT NOT NULL, boot TEXT NOT NULL,
    pid INTEGER NOT NULL, pid_start TEXT NOT NULL, session INTEGER, acquired_at TEXT NOT NULL,
    renewed_at REAL NOT NULL)""",
    """CREATE VIEW IF NOT EXISTS responses AS
SELECT a.participant AS participant, t.condition AS condition, a.item AS item,
       a.rating AS rating, p.order_number AS "order", a.position AS position,
       CASE substr(t.condition, 1, 1) WHEN 'S' THEN 'speaks' ELSE 'listens' END AS role,
       CASE substr(t.condition, 2, 1) WHEN 'S' THEN 'smiles' ELSE 'laughs' END AS expression,
       t.riddle AS riddle, a.rt_s AS rt_s, a.answered_at AS answered_at
FROM answers AS a
JOIN trials AS t ON t.participant = a.participant AND t.position = a.position
JOIN participants AS p ON p.id = a.participant
ORDER BY p.number, a.participant, a.position, a.item_index""",
)
_UNIQUE_NUMBER = "CREATE UNIQUE INDEX IF NOT EXISTS participants_number ON participants(number)"


def now_iso() -> str:
    """The wall-clock time in UTC, ISO 8601 with milliseconds."""
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def sqlite_uri(path: str | Path, **parameters: str) -> str:
    """A ``file:`` URI naming ``path`` exactly (``#``, ``?``, ``%`` and spaces are escaped)."""
    uri = Path(path).absolute().as_uri()
    query = "&".join(f"{key}={value}" for key, value in parameters.items())
    return f"{uri}?{query}" if query else uri


def _busy(error: sqlite3.Error) -> bool:
    text = str(error)
    return "locked" in text or "busy" in text


# --- which process holds a lease ---------------------------------------------------------------

_PROC = Path("/proc/self/stat").exists()


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text(encoding="ascii").strip()
    except OSError:
        return ""


def _process_start(pid: int) -> str | None:
    """A token of the running process ``pid`` that changes when the pid is reused; None when
    no such process runs (a zombie counts as gone)."""
    if _PROC:
        try:
            text = Path(f"/proc/{pid}/stat").read_text(encoding="ascii", errors="replace")
        except OSError:
            return None
        fields = text[text.rfind(")") + 2 :].split()
        if not fields or fields[0] in ("Z", "X", "x"):
            return None
        return fields[19] if len(fields) > 19 else ""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass
    return ""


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


class StudyDatabase:
    """An open study database (use as a context manager, or call :meth:`close`).

    Parameters
    ----------
    path : str or Path
        Created (mode 0600, schema written) when it does not exist.
    study : str
        The study's name: a database of another study is refused.
    timeout_s : float
        How long one write waits for another program's lock before giving up.

    Raises
    ------
    ExperimentError
        Not an SQLite file, an empty file, not a laughlab study database, another study's
        database, a damaged or write-protected file, or locked by another program for longer
        than ``timeout_s``.
    """

    def __init__(self, path: str | Path, *, study: str, timeout_s: float = 30.0) -> None:
        self.path = Path(path)
        self.timeout_s = float(timeout_s)
        self._token = secrets.token_hex(8)
        _usable_or_new(self.path)
        try:
            self.connection = sqlite3.connect(
                sqlite_uri(self.path, mode="rw"),
                uri=True,
                timeout=min(self.timeout_s, 5.0),
                isolation_level=None,
            )
        except sqlite3.Error as error:
            raise self._error(error) from None
        try:
            self._prepare(study)
        except sqlite3.Error as error:
            self.connection.close()
            raise self._error(error) from None
        except BaseException:
            self.connection.close()
            raise

    def _error(self, error: sqlite3.Error) -> ExperimentError:
        text = str(error)
        if _busy(error):
            return ExperimentError(
                f"{self.path}: the study database stayed locked by another program for"
                f" {self.timeout_s:g} s ({text}); is another program writing to it?"
            )
        if "not a database" in text or "malformed" in text or "corrupt" in text:
            return ExperimentError(f"{self.path}: not a readable study database ({text})")
        if "readonly" in text or "unable to open" in text:
            return ExperimentError(
                f"{self.path}: cannot write the study database ({text}); its folder must be"
                " writable (SQLite keeps its -wal and -shm files beside it)"
            )
        return ExperimentError(f"{self.path}: database error ({text})")

    # --- the one write path ---------------------------------------------------------------

    def _retry(self, work: Callable[[], _T]) -> _T:
        """Run ``work``; while another program holds the lock, wait and run it again."""
        deadline = time.monotonic() + self.timeout_s
        pause = 0.02
        while True:
            try:
                return work()
            except sqlite3.OperationalError as error:
                if not _busy(error) or time.monotonic() >= deadline:
                    raise self._error(error) from None
            except sqlite3.Error as error:
                raise self._error(error) from None
            time.sleep(pause)
            pause = min(pause * 2, 0.25)

    def _write(self, work: Callable[[sqlite3.Connection], _T]) -> _T:
        """Run ``work`` in one committed transaction (rolled back if it raises)."""
        connection = self.connection

        def attempt() -> _T:
            connection.execute("BEGIN IMMEDIATE")
            try:
                result = work(connection)
                connection.execute("COMMIT")
            except BaseException:
                if connection.in_transaction:
                    connection.execute("ROLLBACK")
                raise
            return result

        return self._retry(attempt)

    def _read(self, work: Callable[[sqlite3.Connection], _T]) -> _T:
        return self._retry(lambda: work(self.connection))

    def _checkpoint(self) -> None:
        """Copy the WAL into the main file as far as readers allow (never waits, never fails)."""
        with contextlib.suppress(sqlite3.Error):
            self.connection.execute("PRAGMA wal_checkpoint(PASSIVE)").fetchall()

    def _prepare(self, study: str) -> None:
        db = self.connection
        check = self._read(lambda c: c.execute("PRAGMA quick_check").fetchall())
        if not check or check[0][0] != "ok":
            problems = [
                line.strip()
                for row in check
                for line in str(row[0]).splitlines()
                if line.strip() and not line.startswith("***")
            ] or ["no answer from SQLite's check"]
            more = f" and {len(problems) - 2} more" if len(problems) > 2 else ""
            raise ExperimentError(
                f"{self.path}: the study database is damaged ({'; '.join(problems[:2])}{more});"
                " restore it from a backup"
            )
        tables = self._read(lambda c: {r[0] for r in c.execute("SELECT name FROM sqlite_master")})
        if not tables:
            raise ExperimentError(
                f"{self.path}: an SQLite file without tables, not a study database (copied"
                " without its -wal file?)"
            )
        if "meta" not in tables:
            raise ExperimentError(f"{self.path}: an SQLite file, but not a laughlab study database")
        self._retry(lambda: db.execute("PRAGMA journal_mode=WAL").fetchall())
        db.execute("PRAGMA synchronous=FULL")
        db.execute("PRAGMA foreign_keys=ON")
        self._write(lambda c: _upgrade(c, self.path, study))
        self._checkpoint()

    def transaction(self) -> _Transaction:
        """``with db.transaction():`` — one committed unit (BEGIN IMMEDIATE … COMMIT)."""
        return _Transaction(self)

    def close(self) -> None:
        """Give back this program's leases and close (a killed program's are taken over)."""
        with contextlib.suppress(sqlite3.Error, ExperimentError):
            if not self.connection.in_transaction:
                self.connection.execute("DELETE FROM leases WHERE token = ?", (self._token,))
        self._checkpoint()
        self.connection.close()

    def __enter__(self) -> StudyDatabase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- leases ---------------------------------------------------------------------------

    def lease(self, participant: str) -> Lease | None:
        """The participant's lease row, whoever holds it (None: no session holds them)."""
        row = self._read(
            lambda c: c.execute(
                "SELECT participant, token, host, boot, pid, pid_start, session, acquired_at,"
                " renewed_at FROM leases WHERE participant = ?",
                (participant,),
            ).fetchone()
        )
        return None if row is None else Lease(*row)

    def held_elsewhere(self, participant: str) -> Lease | None:
        """The live lease of another session on ``participant`` (None: free, or ours)."""
        lease = self.lease(participant)
        if lease is None or lease.token == self._token or not lease.alive():
            return None
        return lease

    def busy_message(self, lease: Lease) -> str:
        return (
            f"{self.path}: participant {lease.participant!r} is in a session right now"
            f" ({lease.describe()}); one participant runs in one session at a time"
        )

    def _claim(self, connection: sqlite3.Connection, participant: str) -> None:
        """Take ``participant``'s lease in the current transaction, or refuse."""
        row = connection.execute(
            "SELECT participant, token, host, boot, pid, pid_start, session, acquired_at,"
            " renewed_at FROM leases WHERE participant = ?",
            (participant,),
        ).fetchone()
        if row is not None:
            lease = Lease(*row)
            if lease.token != self._token and lease.alive():
                raise ExperimentError(self.busy_message(lease))
        connection.execute(
            "INSERT OR REPLACE INTO leases VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
            _my_lease(participant, self._token),
        )

    def _held(
        self, connection: sqlite3.Connection, participant: str, session: int | None = None
    ) -> None:
        """Refuse a write unless this program holds ``participant`` (in ``session``)."""
        row = connection.execute(
            "SELECT token, session FROM leases WHERE participant = ?", (participant,)
        ).fetchone()
        if row is None or row[0] != self._token:
            raise ExperimentError(
                f"{self.path}: this session no longer holds participant {participant!r}"
                " (another session took them over, or none was opened); nothing more is"
                " written by this one"
            )
        if session is not None and row[1] != session:
            raise ExperimentError(
                f"{self.path}: session {session} is not participant {participant!r}'s"
                f" current session ({row[1]})"
            )
        connection.execute(
            "UPDATE leases SET renewed_at = ? WHERE participant = ?", (time.time(), participant)
        )

    # --- participants ---------------------------------------------------------------------

    def participant(self, participant: str) -> ParticipantRecord | None:
        """The stored participant, or None if they never started."""
        return self._read(lambda c: _participant(c, participant))

    def next_number(self) -> int:
        """The number the next new participant would get now (1 + the highest so far)."""
        return self._read(_next_number)

    def design_problem(self, config: StudyConfig) -> str | None:
        """Why sessions of ``config`` would be refused for its design (None: they would not)."""
        return self._read(lambda c: design_problem_in(c, self.path, config))

    def resume_position(self, participant: str) -> int:
        """The first trial (1-based) without all nine answers; 5 when all are answered."""
        return self._read(lambda c: _resume_position(c, participant))

    # --- sessions, answers, events --------------------------------------------------------

    def start_session(self, participant: str, *, kind: str, start_position: int) -> int:
        """Open a session row for a participant this program holds; returns its id."""

        def work(c: sqlite3.Connection) -> int:
            self._held(c, participant)
            cursor = c.execute(
                "INSERT INTO sessions (participant, kind, start_position, started_at)"
                " VALUES (?, ?, ?, ?)",
                (participant, kind, start_position, now_iso()),
            )
            assert cursor.lastrowid is not None
            c.execute(
                "UPDATE leases SET session = ? WHERE participant = ?",
                (cursor.lastrowid, participant),
            )
            return cursor.lastrowid

        return self._write(work)

    def save_answer(
        self, session: int, participant: str, trial: Trial, *, item: str, rating: int, rt_s: float
    ) -> None:
        """Store one answer and commit it at once (replacing an earlier answer to the item)."""

        def work(c: sqlite3.Connection) -> None:
            self._held(c, participant, session)
            c.execute(
                "INSERT OR REPLACE INTO answers VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (participant, trial.position, item, ITEMS.index(item), int(rating),
                 float(rt_s), now_iso(), session),
            )  # fmt: skip

        self._write(work)

    def finish_trial(self, participant: str, position: int) -> None:
        """Mark a trial done; the main file then holds it (the WAL is checkpointed)."""

        def work(c: sqlite3.Connection) -> None:
            self._held(c, participant)
            c.execute(
                "UPDATE trials SET finished_at = ? WHERE participant = ? AND position = ?",
                (now_iso(), participant, position),
            )

        self._write(work)
        self._checkpoint()

    def finish_session(self, session: int, participant: str, *, completed: bool) -> None:
        """Close the session and give back its lease; a completed one marks the participant
        as finished."""

        def work(c: sqlite3.Connection) -> None:
            stamp = now_iso()
            c.execute("UPDATE sessions SET ended_at = ? WHERE id = ?", (stamp, session))
            if completed:
                self._held(c, participant, session)
                c.execute(
                    "UPDATE participants SET finished_at = ? WHERE id = ?", (stamp, participant)
                )
            c.execute(
                "DELETE FROM leases WHERE participant = ? AND token = ?", (participant, self._token)
            )

        self._write(work)
        self._checkpoint()

    def log(self, session: int, entries: list[LogEntry]) -> None:
        """Append session log entries (committed together)."""
        if not entries:
            return
        rows = [
            (session, e.t, e.state, e.kind, type(e.what).__name__, _detail(e.what)) for e in entries
        ]
        self._write(
            lambda c: c.executemany(
                "INSERT INTO events (session, t_s, state, kind, what, detail)"
                " VALUES (?, ?, ?, ?, ?, ?)",
                rows,
            )
        )

    def responses(self) -> list[tuple[object, ...]]:
        """Every answer as a row of :data:`TIDY_COLUMNS`."""
        return self._read(lambda c: c.execute("SELECT * FROM responses").fetchall())

    def answer_count(self) -> int:
        return int(self._read(lambda c: c.execute("SELECT COUNT(*) FROM answers").fetchone()[0]))


class _Transaction:
    def __init__(self, db: StudyDatabase) -> None:
        self.db = db

    def __enter__(self) -> None:
        self.db._retry(lambda: self.db.connection.execute("BEGIN IMMEDIATE"))

    def __exit__(self, kind: object, value: object, traceback: object) -> None:
        self.db.connection.execute("COMMIT" if kind is None else "ROLLBACK")


# --- statements used inside transactions ---------------------------------------------------------


def _upgrade(c: sqlite3.Connection, path: Path, study: str) -> None:
    """Create what is missing, check the study and the schema, upgrade version 1."""
    for statement in _TABLES:
        c.execute(statement)
    c.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
    c.execute("INSERT OR IGNORE INTO meta VALUES ('study', ?)", (study,))
    stored = dict(c.execute("SELECT key, value FROM meta").fetchall())
    if stored.get("study") != study:
        raise ExperimentError(
            f"{path}: this database belongs to study {stored.get('study')!r}, not {study!r}"
        )
    if stored.get("schema") not in ("1", str(SCHEMA_VERSION)):
        raise ExperimentError(f"{path}: unknown database schema ({stored.get('schema')})")
    try:
        c.execute(_UNIQUE_NUMBER)
    except sqlite3.IntegrityError:
        shared = c.execute(
            "SELECT number, group_concat(id, ', ') FROM participants GROUP BY number"
            " HAVING COUNT(*) > 1 ORDER BY number"
        ).fetchone()
        raise ExperimentError(
            f"{path}: participants {shared[1]} share number {shared[0]} (registered at once by"
            " an older laughlab); give one of them a free number before running more sessions"
        ) from None
    c.execute("UPDATE meta SET value = ? WHERE key = 'schema'", (str(SCHEMA_VERSION),))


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


def _detail(what: object) -> str:
    fields = asdict(what) if is_dataclass(what) and not isinstance(what, type) else {}
    fields.pop("t", None)
    return json.dumps(fields, default=str, ensure_ascii=False)


# --- the file ----------------------------------------------------------------------------------


def _usable_or_new(path: Path) -> None:
    """Check an existing file can be written as the experimenter allows, or create a new one."""
    try:
        info = path.stat()
    except FileNotFoundError:
        info = None
    except OSError as error:
        raise ExperimentError(f"{path}: cannot use the study database ({error.strerror})") from None
    if info is None:
        if not path.parent.is_dir():
            raise ExperimentError(f"{path}: no such folder ({path.parent})")
        _create(path)
        return
    if stat.S_ISDIR(info.st_mode):
        raise ExperimentError(f"{path}: is a folder, not a study database")
    if not stat.S_ISREG(info.st_mode):
        raise ExperimentError(f"{path}: not a regular file, so not a study database")
    if info.st_size == 0:
        raise ExperimentError(
            f"{path}: an empty file, not a study database (laughlab never leaves one); delete"
            " it to start a new study there"
        )
    problem = write_protection(path, info)
    if problem is not None:
        raise ExperimentError(problem)


def write_protection(path: Path, info: os.stat_result) -> str | None:
    """Why laughlab must not write to ``path`` (None: it may).

    The experimenter's intent counts, not only the permission check: a file without write
    permission for its owner (0444) is protected even for root, who could write it anyway.
    """
    mode = stat.S_IMODE(info.st_mode)
    protected = (
        not os.access(path, os.W_OK)
        or not mode & 0o222
        or (info.st_uid == os.geteuid() and not mode & stat.S_IWUSR)
    )
    if not protected:
        return None
    return (
        f"{path}: the study database is write-protected (mode {mode:04o}), so laughlab does"
        " not write to it; make it writable (chmod u+w) to run sessions in it"
    )


def _create(path: Path) -> None:
    """Write a new, complete study database (mode 0600) and link it into place atomically."""
    _remove_leftovers(path)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.new")
    temporary.unlink(missing_ok=True)
    try:
        descriptor = os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
    except OSError as error:
        raise ExperimentError(
            f"{path}: cannot create the study database ({error.strerror})"
        ) from None
    os.close(descriptor)
    try:
        connection = sqlite3.connect(temporary, isolation_level=None)
        try:
            connection.execute("PRAGMA journal_mode=WAL")
            connection.execute("BEGIN IMMEDIATE")
            for statement in _TABLES:
                connection.execute(statement)
            connection.execute(_UNIQUE_NUMBER)
            connection.execute("INSERT INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
            connection.execute("COMMIT")
        finally:
            connection.close()
        try:
            os.link(temporary, path)
        except FileExistsError:
            pass  # another program created it meanwhile: use theirs
        except OSError as error:
            if error.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV):
                raise
            if not path.exists():  # a file system without hard links
                os.rename(temporary, path)
    except sqlite3.Error as error:
        raise ExperimentError(f"{path}: cannot create the study database ({error})") from None
    finally:
        for suffix in ("", "-wal", "-shm", "-journal"):
            Path(f"{temporary}{suffix}").unlink(missing_ok=True)


def _remove_leftovers(path: Path) -> None:
    """Remove the half-made files of a creation that was killed (their process is gone)."""
    for leftover in path.parent.glob(f".{path.name}.*.new*"):
        pid = leftover.name[len(path.name) + 2 :].split(".", 1)[0]
        if pid.isdigit() and int(pid) != os.getpid() and _process_start(int(pid)) is None:
            leftover.unlink(missing_ok=True)


# --- reading and exporting -----------------------------------------------------------------------


@contextlib.contextmanager
def read_only(path: str | Path) -> Iterator[sqlite3.Connection]:
    """A read-only connection to a study database, wherever it lies.

    ``mode=ro`` first. A database in a read-only folder (or medium) whose ``-shm`` file is
    missing cannot be opened that way (SQLite would create it): without a ``-wal`` file holding
    answers it is opened ``immutable``; otherwise the database and its ``-wal`` are copied into
    a private temporary folder and read there, so no committed answer is missed.

    Raises
    ------
    ExperimentError
        No such file, or SQLite cannot open it.
    """
    path = Path(path)
    if not path.is_file():
        raise ExperimentError(f"{path}: no such study database")
    wal, shm = Path(f"{path}-wal"), Path(f"{path}-shm")
    connection = None
    try:
        connection = sqlite3.connect(sqlite_uri(path, mode="ro"), uri=True, timeout=5.0)
        connection.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
    except sqlite3.OperationalError as error:
        if connection is not None:
            connection.close()
        if shm.exists() or _busy(error):
            raise ExperimentError(f"{path}: cannot open the study database ({error})") from None
    except sqlite3.DatabaseError as error:
        if connection is not None:
            connection.close()
        raise ExperimentError(f"{path}: not a readable study database ({error})") from None
    else:
        try:
            yield connection
        finally:
            connection.close()
        return
    if not wal.exists() or wal.stat().st_size == 0:
        connection = sqlite3.connect(sqlite_uri(path, mode="ro", immutable="1"), uri=True)
        try:
            yield connection
        finally:
            connection.close()
        return
    with tempfile.TemporaryDirectory(prefix="laughlab-") as folder:
        copy = Path(folder) / "study.db"
        shutil.copyfile(path, copy)
        shutil.copyfile(wal, Path(f"{copy}-wal"))
        connection = sqlite3.connect(copy)
        try:
            yield connection
        finally:
            connection.close()


def response_rows(path: str | Path) -> list[tuple[object, ...]]:
    """Every answer of a study database (read-only), as rows of :data:`TIDY_COLUMNS`.

    Raises
    ------
    ExperimentError
        No such file, not a laughlab study database, or unreadable.
    """
    path = Path(path)
    with read_only(path) as connection:
        try:
            names = {row[0] for row in connection.execute("SELECT name FROM sqlite_master")}
            if "meta" not in names or "responses" not in names:
                raise ExperimentError(f"{path}: not a laughlab study database")
            return connection.execute("SELECT * FROM responses").fetchall()
        except sqlite3.Error as error:
            raise ExperimentError(f"{path}: not a readable study database ({error})") from None


read_responses = response_rows
"""The former name of :func:`response_rows`."""

FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")
"""A text cell starting with one of these is a formula to a spreadsheet (OWASP, CSV injection)."""


def _cell(value: object) -> object:
    if isinstance(value, float):
        return round(value, 3)
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value  # shown as text, never evaluated
    return value


def _check_output(out: Path, database: Path | None) -> None:
    if out.is_dir():
        raise ExperimentError(f"{out}: is a folder; give --out a file name (responses.csv)")
    if not out.parent.is_dir():
        raise ExperimentError(f"{out}: no such folder ({out.parent})")
    if database is not None:
        names = {f"{database.name}{suffix}" for suffix in ("", "-wal", "-shm", "-journal")}
        same_folder = out.parent.resolve() == database.parent.resolve()
        if (same_folder and out.name in names) or (
            out.exists() and os.path.samefile(out, database)
        ):
            raise ExperimentError(
                f"{out}: is the study database itself; the CSV would replace it (give --out"
                " another file, e.g. responses.csv)"
            )
    if out.is_file():
        with out.open("rb") as stream:
            if stream.read(len(SQLITE_MAGIC)) == SQLITE_MAGIC:
                raise ExperimentError(
                    f"{out}: is an SQLite database; laughlab does not replace it with a CSV"
                    " (give --out another file)"
                )


def write_responses_csv(
    rows: list[tuple[object, ...]], out: str | Path, *, database: str | Path | None = None
) -> None:
    """Write tidy responses (rows of :data:`TIDY_COLUMNS`) as CSV, atomically, owner-only.

    Text cells a spreadsheet would run as a formula are written with a leading ``'``. The file
    is created with mode 0600 (participant data). ``--out`` may not be a folder, an SQLite
    database or ``database`` itself (or its ``-wal``/``-shm``).
    """
    import csv

    out = Path(out)
    _check_output(out, None if database is None else Path(database))
    temporary = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    temporary.unlink(missing_ok=True)
    try:
        descriptor = os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
        with os.fdopen(descriptor, "w", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow(TIDY_COLUMNS)
            for row in rows:
                writer.writerow(_cell(v) for v in row)
        os.replace(temporary, out)
    except OSError as error:
        raise ExperimentError(f"{out}: cannot write ({error.strerror or error})") from None
    finally:
        temporary.unlink(missing_ok=True)
