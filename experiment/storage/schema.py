"""The study database's schema: its tables, the ``responses`` view with the tidy columns of
the analysis (:data:`TIDY_COLUMNS`), the schema version, and :func:`_upgrade`, which creates
what is missing, checks the study and brings a version-1 database to :data:`SCHEMA_VERSION` in
the transaction that opens it."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from experiment.errors import ExperimentError

SCHEMA_VERSION = 2
"""2 added ``leases`` and the UNIQUE participant number; a version-1 database is upgraded."""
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
