"""Reading and validating study responses: the tidy CSV or a study SQLite database.

A study database holds a table or view named ``responses`` with the tidy columns (see
:mod:`analysis`); both sources are validated by :func:`validate_responses`. A database is
opened read-only wherever it lies: any file name (its URI is escaped), a read-only folder or
medium (see :func:`_read_only`). This module keeps its own few lines of SQLite opening rather
than importing :mod:`experiment`'s: the analysis depends on no other package of the project.
"""

from __future__ import annotations

import contextlib
import shutil
import sqlite3
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.design import (
    CONDITIONS,
    ITEMS,
    OPTIONAL_COLUMNS,
    RATING_MAX,
    RATING_MIN,
    REQUIRED_COLUMNS,
)
from analysis.errors import AnalysisError

SQLITE_MAGIC = b"SQLite format 3\x00"
RESPONSES_TABLE = "responses"
KEY_COLUMNS = ("participant", "condition", "item")


def read_responses(path: str | Path) -> pd.DataFrame:
    """Read and validate the responses of a study, from a tidy CSV or a study SQLite database.

    Parameters
    ----------
    path : str or Path
        A tidy responses CSV, or an SQLite file with a table or view named ``responses``.

    Returns
    -------
    pd.DataFrame
        The validated responses (see :func:`validate_responses`).

    Raises
    ------
    AnalysisError
        The file is missing or unreadable, or its content fails validation; the message names
        the file, the line (CSV) or row (database) and the offending value.
    """
    path = Path(path)
    if not path.is_file():
        raise AnalysisError(f"{path}: no such file")
    with path.open("rb") as stream:
        is_sqlite = stream.read(len(SQLITE_MAGIC)) == SQLITE_MAGIC
    if is_sqlite:
        return validate_responses(_read_database(path), source=f"{path} (table {RESPONSES_TABLE})")
    frame = _read_csv(path)
    frame.index = pd.RangeIndex(2, len(frame) + 2)  # line numbers: the header is line 1
    return validate_responses(frame, source=str(path), row_word="line")


def _read_csv(path: Path) -> pd.DataFrame:
    try:
        return pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise AnalysisError(f"{path}: the file is empty") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as error:
        detail = " ".join(str(error).split())
        raise AnalysisError(f"{path}: not a readable CSV file ({detail})") from None


def sqlite_uri(path: Path, **parameters: str) -> str:
    """A ``file:`` URI naming ``path`` exactly (``#``, ``?``, ``%`` and spaces escaped)."""
    query = "&".join(f"{key}={value}" for key, value in parameters.items())
    return f"{path.absolute().as_uri()}?{query}"


@contextlib.contextmanager
def _read_only(path: Path) -> Iterator[sqlite3.Connection]:
    """Open a database for reading only, also in a read-only folder or medium.

    ``mode=ro`` first. A WAL database whose ``-shm`` file is missing cannot be opened that way
    in a folder SQLite may not write: without a ``-wal`` file it is opened ``immutable``;
    with one, the database and its ``-wal`` are copied to a private temporary folder and read
    there, so no committed answer is missed.
    """
    connection = None
    try:
        connection = sqlite3.connect(sqlite_uri(path, mode="ro"), uri=True, timeout=5.0)
        connection.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()
    except sqlite3.OperationalError as error:
        if connection is not None:
            connection.close()
        if Path(f"{path}-shm").exists() or "locked" in str(error):
            raise AnalysisError(f"{path}: cannot open the study database ({error})") from None
    except sqlite3.DatabaseError as error:
        if connection is not None:
            connection.close()
        raise AnalysisError(f"{path}: cannot read the study database ({error})") from None
    else:
        try:
            yield connection
        finally:
            connection.close()
        return
    wal = Path(f"{path}-wal")
    if not wal.exists() or wal.stat().st_size == 0:
        connection = sqlite3.connect(sqlite_uri(path, mode="ro", immutable="1"), uri=True)
        try:
            yield connection
        finally:
            connection.close()
        return
    with tempfile.TemporaryDirectory(prefix="laughlab-analysis-") as folder:
        copy = Path(folder) / "study.db"
        shutil.copyfile(path, copy)
        shutil.copyfile(wal, Path(f"{copy}-wal"))
        connection = sqlite3.connect(copy)
        try:
            yield connection
        finally:
            connection.close()


def _read_database(path: Path) -> pd.DataFrame:
    with _read_only(path) as connection:
        return _read_responses_table(path, connection)


def _read_responses_table(path: Path, connection: sqlite3.Connection) -> pd.DataFrame:
    try:
        names = [
            row[0]
            for row in connection.execute(
                "SELECT name FROM sqlite_master WHERE type IN ('table', 'view')"
            )
        ]
        if RESPONSES_TABLE not in names:
            shown = ", ".join(sorted(names)) or "none"
            raise AnalysisError(
                f"{path}: no table or view named {RESPONSES_TABLE!r} (tables: {shown})"
            )
        frame = pd.read_sql_query(f"SELECT * FROM {RESPONSES_TABLE}", connection)
    except (sqlite3.Error, pd.errors.DatabaseError) as error:
        raise AnalysisError(f"{path}: cannot read the study database ({error})") from None
    frame.index = pd.RangeIndex(1, len(frame) + 1)
    return frame


def validate_responses(
    frame: pd.DataFrame, *, source: str = "responses", row_word: str = "row"
) -> pd.DataFrame:
    """Check a tidy responses table and return a clean copy.

    Parameters
    ----------
    frame : pd.DataFrame
        One row per answer: ``participant, condition, item, rating`` then any of ``order,
        position, role, expression, riddle, rt_s, answered_at``. Its index labels the rows in
        error messages (file line numbers when read from a CSV).
    source : str
        What the table is, for error messages (a file name).
    row_word : str
        How a row is called in error messages (``"line"`` for a CSV file).

    Returns
    -------
    pd.DataFrame
        The required columns first (``participant``, ``condition``, ``item`` as str,
        ``rating`` as float, NaN for an empty answer), then the optional columns present, in
        the original row order.

    Raises
    ------
    AnalysisError
        A missing column, an empty table, an empty participant id, an unknown condition or
        item, a rating that is not an integer from 1 to 5, or the same answer given twice.
    """
    missing = [name for name in REQUIRED_COLUMNS if name not in frame.columns]
    if missing:
        has = ", ".join(map(str, frame.columns)) or "none"
        raise AnalysisError(f"{source}: missing column(s) {', '.join(missing)} (has: {has})")
    if frame.empty:
        raise AnalysisError(f"{source}: no responses")
    extra = [name for name in OPTIONAL_COLUMNS if name in frame.columns]
    clean = pd.DataFrame(index=frame.index)
    for column in KEY_COLUMNS:
        clean[column] = _text(frame[column])
    where = _Where(source, row_word, frame.index)
    _check_values(clean, where)
    clean["rating"] = _ratings(frame["rating"], where)
    _check_duplicates(clean, where)
    for column in extra:
        clean[column] = frame[column].to_numpy()
    return clean.reset_index(drop=True)


class _Where:
    """Formats the location of a row for error messages."""

    def __init__(self, source: str, row_word: str, index: pd.Index) -> None:
        self.source, self.row_word, self.index = source, row_word, index

    def __call__(self, positions: np.ndarray) -> str:
        return f"{self.source} {self.row_word} {self.index[int(positions[0])]}"


def _text(column: pd.Series) -> pd.Series:
    """Each value as stripped text ("" for a missing one); each distinct value is converted once."""
    codes, uniques = pd.factorize(column, use_na_sentinel=True)
    stripped = np.array([str(value).strip() for value in uniques] + [""], dtype=object)
    return pd.Series(stripped[codes], index=column.index, dtype=object)


def _check_values(clean: pd.DataFrame, where: _Where) -> None:
    empty = np.flatnonzero((clean["participant"] == "").to_numpy())
    if empty.size:
        raise AnalysisError(f"{where(empty)}: empty participant id")
    for column, allowed in (("condition", CONDITIONS), ("item", ITEMS)):
        bad = np.flatnonzero(~clean[column].isin(allowed).to_numpy())
        if bad.size:
            value = clean[column].iloc[bad[0]]
            raise AnalysisError(
                f"{where(bad)}: {column}={value!r} is not one of {', '.join(allowed)}"
            )


def _ratings(column: pd.Series, where: _Where) -> pd.Series:
    if pd.api.types.is_numeric_dtype(column) and not pd.api.types.is_bool_dtype(column):
        values = column.to_numpy(dtype=float)  # numbers already: NaN is an empty answer
    else:
        text = _text(column)
        blank = (text == "") | (text.str.upper() == "NA")
        numbers = pd.to_numeric(text.where(~blank, None), errors="coerce").astype(float)
        values = numbers.to_numpy()
        not_number = np.flatnonzero(np.isnan(values) & ~blank.to_numpy())
        if not_number.size:
            value = text.iloc[not_number[0]]
            raise AnalysisError(f"{where(not_number)}: rating={value!r} is not a number")
    with np.errstate(invalid="ignore"):
        bad = np.flatnonzero(
            ~np.isnan(values)
            & ((values != np.round(values)) | (values < RATING_MIN) | (values > RATING_MAX))
        )
    if bad.size:
        value = _text(column).iloc[bad[0]]
        raise AnalysisError(
            f"{where(bad)}: rating={value} is not an integer from {RATING_MIN} to {RATING_MAX}"
        )
    return pd.Series(values, index=column.index)


def _check_duplicates(clean: pd.DataFrame, where: _Where) -> None:
    repeated = clean.duplicated(subset=list(KEY_COLUMNS), keep=False).to_numpy()
    if not repeated.any():
        return
    first = int(np.flatnonzero(repeated)[0])
    key = clean.iloc[first][list(KEY_COLUMNS)]
    same = np.flatnonzero(
        repeated
        & (clean["participant"] == key["participant"]).to_numpy()
        & (clean["condition"] == key["condition"]).to_numpy()
        & (clean["item"] == key["item"]).to_numpy()
    )
    others = ", ".join(str(where.index[int(position)]) for position in same[1:])
    raise AnalysisError(
        f"{where(same)}: duplicated answer participant={key['participant']!r} "
        f"condition={key['condition']!r} item={key['item']!r} (again at {where.row_word} {others})"
    )
