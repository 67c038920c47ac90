"""The open study database, :class:`StudyDatabase`: its connection and the one write path
(one ``BEGIN IMMEDIATE`` transaction, run again while another program holds the lock), the
checks made on opening, the leases it takes and checks, and its reads and writes of
participants, sessions, answers and the event log, each answer committed the moment it is
given and the WAL checkpointed after every trial."""

from __future__ import annotations

import contextlib
import json
import secrets
import sqlite3
import time
from collections.abc import Callable
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import TypeVar

from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.plan import Trial
from experiment.session import LogEntry
from experiment.storage.connection import _busy, _usable_or_new, now_iso, sqlite_uri
from experiment.storage.schema import _upgrade
from experiment.storage.sessions import (
    Lease,
    ParticipantRecord,
    _my_lease,
    _next_number,
    _participant,
    _resume_position,
    design_problem_in,
)

_T = TypeVar("_T")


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


def _detail(what: object) -> str:
    fields = asdict(what) if is_dataclass(what) and not isinstance(what, type) else {}
    fields.pop("t", None)
    return json.dumps(fields, default=str, ensure_ascii=False)
