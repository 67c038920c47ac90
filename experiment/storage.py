"""The study database: one SQLite file per study, every answer committed the moment it is given.

WAL journal with ``synchronous=FULL``: a committed answer survives a crash or a power cut. The
file is created readable and writable by its owner only (mode 0600); SQLite gives its ``-wal``
and ``-shm`` files the same mode. Tables: ``participants``, ``trials`` (the plan, stored when a
participant first starts, so a resumed session keeps its order), ``sessions``, ``answers``
(one row per participant, position and item: an answer given again replaces the earlier one),
``answers_redone`` (answers set aside when a finished participant is run again) and ``events``
(the timestamped session log). The view ``responses`` has the tidy columns of the analysis.
"""

from __future__ import annotations

import json
import os
import sqlite3
import stat
from dataclasses import asdict, dataclass, is_dataclass
from datetime import UTC, datetime
from pathlib import Path

from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.plan import Plan, Trial, check_participant_id
from experiment.session import LogEntry

SCHEMA_VERSION = 1
TIDY_COLUMNS = (
    "participant", "condition", "item", "rating",
    "order", "position", "role", "expression", "riddle", "rt_s", "answered_at",
)  # fmt: skip
"""Columns of the ``responses`` view and of the exported CSV, in this order."""

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participants (
    id TEXT PRIMARY KEY, number INTEGER NOT NULL, order_number INTEGER NOT NULL,
    created_at TEXT NOT NULL, finished_at TEXT);
CREATE TABLE IF NOT EXISTS trials (
    participant TEXT NOT NULL REFERENCES participants(id), position INTEGER NOT NULL,
    condition TEXT NOT NULL CHECK (condition IN ('SS', 'SL', 'LS', 'LL')), riddle TEXT NOT NULL,
    finished_at TEXT, PRIMARY KEY (participant, position));
CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY, participant TEXT NOT NULL REFERENCES participants(id),
    kind TEXT NOT NULL, start_position INTEGER NOT NULL, started_at TEXT NOT NULL,
    ended_at TEXT);
CREATE TABLE IF NOT EXISTS answers (
    participant TEXT NOT NULL, position INTEGER NOT NULL, item TEXT NOT NULL,
    item_index INTEGER NOT NULL, rating INTEGER NOT NULL CHECK (rating BETWEEN 1 AND 5),
    rt_s REAL NOT NULL, answered_at TEXT NOT NULL, session INTEGER NOT NULL,
    PRIMARY KEY (participant, position, item),
    FOREIGN KEY (participant, position) REFERENCES trials(participant, position));
CREATE TABLE IF NOT EXISTS answers_redone (
    participant TEXT NOT NULL, position INTEGER NOT NULL, item TEXT NOT NULL,
    rating INTEGER NOT NULL, rt_s REAL NOT NULL, answered_at TEXT NOT NULL,
    session INTEGER NOT NULL, set_aside_at TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY, session INTEGER NOT NULL REFERENCES sessions(id), t_s REAL NOT NULL,
    state TEXT NOT NULL, kind TEXT NOT NULL, what TEXT NOT NULL, detail TEXT NOT NULL);
CREATE VIEW IF NOT EXISTS responses AS
SELECT a.participant AS participant, t.condition AS condition, a.item AS item,
       a.rating AS rating, p.order_number AS "order", a.position AS position,
       CASE substr(t.condition, 1, 1) WHEN 'S' THEN 'speaks' ELSE 'listens' END AS role,
       CASE substr(t.condition, 2, 1) WHEN 'S' THEN 'smiles' ELSE 'laughs' END AS expression,
       t.riddle AS riddle, a.rt_s AS rt_s, a.answered_at AS answered_at
FROM answers AS a
JOIN trials AS t ON t.participant = a.participant AND t.position = a.position
JOIN participants AS p ON p.id = a.participant
ORDER BY p.number, a.participant, a.position, a.item_index;
"""


def now_iso() -> str:
    """The wall-clock time in UTC, ISO 8601 with milliseconds."""
    return datetime.now(UTC).isoformat(timespec="milliseconds")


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
        Created (mode 0600) when it does not exist.
    study : str
        The study's name: a database of another study is refused.
    timeout_s : float
        How long to wait for another program's lock before giving up.

    Raises
    ------
    ExperimentError
        Not an SQLite file, not a laughlab study database, another study's database, a damaged
        file, or locked by another program.
    """

    def __init__(self, path: str | Path, *, study: str, timeout_s: float = 2.0) -> None:
        self.path = Path(path)
        _create_private(self.path)
        try:
            self.connection = sqlite3.connect(self.path, timeout=timeout_s, isolation_level=None)
        except sqlite3.Error as error:
            raise self._error(error) from None
        try:
            self._prepare(study)
        except sqlite3.Error as error:
            self.connection.close()
            raise self._error(error) from None
        except ExperimentError:
            self.connection.close()
            raise

    def _error(self, error: sqlite3.Error) -> ExperimentError:
        text = str(error)
        if "locked" in text or "busy" in text:
            return ExperimentError(
                f"{self.path}: the study database is locked by another program ({text});"
                " is another session running?"
            )
        if "not a database" in text or "malformed" in text or "corrupt" in text:
            return ExperimentError(f"{self.path}: not a readable study database ({text})")
        return ExperimentError(f"{self.path}: database error ({text})")

    def _prepare(self, study: str) -> None:
        db = self.connection
        check = db.execute("PRAGMA quick_check").fetchone()
        if check is None or check[0] != "ok":
            raise ExperimentError(f"{self.path}: the study database is damaged ({check})")
        tables = {row[0] for row in db.execute("SELECT name FROM sqlite_master")}
        if tables and "meta" not in tables:
            raise ExperimentError(f"{self.path}: an SQLite file, but not a laughlab study database")
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=FULL")
        db.execute("PRAGMA foreign_keys=ON")
        db.executescript(f"BEGIN IMMEDIATE;{_SCHEMA}COMMIT;")
        with self.transaction():
            db.execute("INSERT OR IGNORE INTO meta VALUES ('schema', ?)", (str(SCHEMA_VERSION),))
            db.execute("INSERT OR IGNORE INTO meta VALUES ('study', ?)", (study,))
        stored = dict(db.execute("SELECT key, value FROM meta").fetchall())
        if stored.get("study") != study:
            raise ExperimentError(
                f"{self.path}: this database belongs to study {stored.get('study')!r},"
                f" not {study!r}"
            )
        if stored.get("schema") != str(SCHEMA_VERSION):
            raise ExperimentError(f"{self.path}: unknown database schema ({stored.get('schema')})")

    def transaction(self) -> _Transaction:
        """``with db.transaction():`` — one committed unit (BEGIN IMMEDIATE … COMMIT)."""
        return _Transaction(self.connection)

    def close(self) -> None:
        self.connection.close()

    def __enter__(self) -> StudyDatabase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- participants ---------------------------------------------------------------------

    def participant(self, participant: str) -> ParticipantRecord | None:
        """The stored participant, or None if they never started."""
        row = self.connection.execute(
            "SELECT number, order_number, finished_at FROM participants WHERE id = ?",
            (participant,),
        ).fetchone()
        if row is None:
            return None
        trials = self.connection.execute(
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

    def next_number(self) -> int:
        """The number the next new participant gets (1 + the highest so far)."""
        row = self.connection.execute("SELECT MAX(number) FROM participants").fetchone()
        return int(row[0] or 0) + 1

    def register(self, plan: Plan) -> None:
        """Store a new participant and their planned trials."""
        with self.transaction():
            self.connection.execute(
                "INSERT INTO participants VALUES (?, ?, ?, ?, NULL)",
                (plan.participant, plan.number, plan.order, now_iso()),
            )
            self.connection.executemany(
                "INSERT INTO trials VALUES (?, ?, ?, ?, NULL)",
                [(plan.participant, t.position, t.condition, t.riddle.id) for t in plan.trials],
            )

    def resume_position(self, participant: str) -> int:
        """The first trial (1-based) without all nine answers; 5 when all are answered."""
        counts = dict(
            self.connection.execute(
                "SELECT position, COUNT(*) FROM answers WHERE participant = ? GROUP BY position",
                (participant,),
            ).fetchall()
        )
        for position in range(1, 5):
            if counts.get(position, 0) < len(ITEMS):
                return position
        return 5

    def set_aside(self, participant: str) -> int:
        """Move a participant's answers to ``answers_redone`` so they can run again."""
        with self.transaction():
            moved = self.connection.execute(
                "INSERT INTO answers_redone SELECT participant, position, item, rating, rt_s,"
                " answered_at, session, ? FROM answers WHERE participant = ?",
                (now_iso(), participant),
            ).rowcount
            self.connection.execute("DELETE FROM answers WHERE participant = ?", (participant,))
            self.connection.execute(
                "UPDATE participants SET finished_at = NULL WHERE id = ?", (participant,)
            )
            self.connection.execute(
                "UPDATE trials SET finished_at = NULL WHERE participant = ?", (participant,)
            )
        return moved

    # --- sessions, answers, events --------------------------------------------------------

    def start_session(self, participant: str, *, kind: str, start_position: int) -> int:
        """Open a session row; returns its id."""
        with self.transaction():
            cursor = self.connection.execute(
                "INSERT INTO sessions (participant, kind, start_position, started_at)"
                " VALUES (?, ?, ?, ?)",
                (participant, kind, start_position, now_iso()),
            )
        assert cursor.lastrowid is not None
        return cursor.lastrowid

    def save_answer(
        self, session: int, participant: str, trial: Trial, *, item: str, rating: int, rt_s: float
    ) -> None:
        """Store one answer and commit it at once (replacing an earlier answer to the item)."""
        with self.transaction():
            self.connection.execute(
                "INSERT OR REPLACE INTO answers VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (participant, trial.position, item, ITEMS.index(item), int(rating),
                 float(rt_s), now_iso(), session),
            )  # fmt: skip

    def finish_trial(self, participant: str, position: int) -> None:
        with self.transaction():
            self.connection.execute(
                "UPDATE trials SET finished_at = ? WHERE participant = ? AND position = ?",
                (now_iso(), participant, position),
            )

    def finish_session(self, session: int, participant: str, *, completed: bool) -> None:
        """Close the session; a completed one marks the participant as finished."""
        with self.transaction():
            stamp = now_iso()
            self.connection.execute(
                "UPDATE sessions SET ended_at = ? WHERE id = ?", (stamp, session)
            )
            if completed:
                self.connection.execute(
                    "UPDATE participants SET finished_at = ? WHERE id = ?", (stamp, participant)
                )

    def log(self, session: int, entries: list[LogEntry]) -> None:
        """Append session log entries (committed together)."""
        if not entries:
            return
        rows = [
            (session, e.t, e.state, e.kind, type(e.what).__name__, _detail(e.what)) for e in entries
        ]
        with self.transaction():
            self.connection.executemany(
                "INSERT INTO events (session, t_s, state, kind, what, detail)"
                " VALUES (?, ?, ?, ?, ?, ?)",
                rows,
            )

    def responses(self) -> list[tuple[object, ...]]:
        """Every answer as a row of :data:`TIDY_COLUMNS`."""
        return self.connection.execute("SELECT * FROM responses").fetchall()

    def answer_count(self) -> int:
        return int(self.connection.execute("SELECT COUNT(*) FROM answers").fetchone()[0])


class _Transaction:
    def __init__(self, connection: sqlite3.Connection) -> None:
        self.connection = connection

    def __enter__(self) -> None:
        self.connection.execute("BEGIN IMMEDIATE")

    def __exit__(self, kind: object, value: object, traceback: object) -> None:
        self.connection.execute("COMMIT" if kind is None else "ROLLBACK")


def _detail(what: object) -> str:
    fields = asdict(what) if is_dataclass(what) and not isinstance(what, type) else {}
    fields.pop("t", None)
    return json.dumps(fields, default=str, ensure_ascii=False)


def _create_private(path: Path) -> None:
    """Create ``path`` empty with mode 0600, or make an existing one 0600."""
    if path.exists():
        if path.is_dir():
            raise ExperimentError(f"{path}: is a folder, not a study database")
        if stat.S_IMODE(path.stat().st_mode) & 0o077:
            os.chmod(path, 0o600)
        return
    if not path.parent.is_dir():
        raise ExperimentError(f"{path}: no such folder ({path.parent})")
    descriptor = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
    os.close(descriptor)


def open_participant(
    db: StudyDatabase, config: StudyConfig, participant: str, *, redo: bool = False
) -> tuple[Plan, int]:
    """Find or register a participant; returns their plan and the position to start from.

    A new participant gets the next number and its order; a returning one keeps the stored
    order and riddles and resumes at the first unanswered trial. A finished participant is
    refused unless ``redo``, which sets their answers aside and starts again at trial 1.
    """
    from experiment.plan import make_plan

    check_participant_id(participant)
    record = db.participant(participant)
    if record is None:
        plan = make_plan(config, participant, db.next_number())
        db.register(plan)
        return plan, 1
    if record.finished and not redo:
        raise ExperimentError(
            f"{db.path}: participant {participant!r} has finished the study"
            " (ask for a redo to run them again)"
        )
    if redo:
        db.set_aside(participant)
    trials = tuple(
        Trial(position, condition, config.riddle(riddle))  # type: ignore[arg-type]
        for position, (condition, riddle) in enumerate(
            zip(record.conditions, record.riddles, strict=True), start=1
        )
    )
    plan = Plan(participant, record.number, record.order, trials)
    return plan, db.resume_position(participant)


def read_responses(path: str | Path) -> list[tuple[object, ...]]:
    """Every answer of a study database (read-only), as rows of :data:`TIDY_COLUMNS`.

    Raises
    ------
    ExperimentError
        No such file, not a laughlab study database, or unreadable.
    """
    path = Path(path)
    if not path.is_file():
        raise ExperimentError(f"{path}: no such study database")
    try:
        connection = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=2.0)
    except sqlite3.Error as error:
        raise ExperimentError(f"{path}: cannot open the study database ({error})") from None
    try:
        names = {row[0] for row in connection.execute("SELECT name FROM sqlite_master")}
        if "meta" not in names or "responses" not in names:
            raise ExperimentError(f"{path}: not a laughlab study database")
        return connection.execute("SELECT * FROM responses").fetchall()
    except sqlite3.Error as error:
        raise ExperimentError(f"{path}: not a readable study database ({error})") from None
    finally:
        connection.close()


def write_responses_csv(rows: list[tuple[object, ...]], out: str | Path) -> None:
    """Write tidy responses (rows of :data:`TIDY_COLUMNS`) as CSV, atomically."""
    import csv

    out = Path(out)
    temporary = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    with temporary.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(TIDY_COLUMNS)
        for row in rows:
            writer.writerow(round(v, 3) if isinstance(v, float) else v for v in row)
    os.replace(temporary, out)
