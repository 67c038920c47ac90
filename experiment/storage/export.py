"""Reading the answers out of a study database: every answer as a row of the tidy columns
(opened read-only), and the CSV export, written atomically and owner-only, with cells a
spreadsheet would run as formulas made inert, and never over the database itself."""

from __future__ import annotations

import os
import sqlite3
from pathlib import Path

from experiment.errors import ExperimentError
from experiment.storage.connection import read_only
from experiment.storage.schema import TIDY_COLUMNS

SQLITE_MAGIC = b"SQLite format 3\x00"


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
