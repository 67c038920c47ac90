"""Opening a study database's file: the clock stamp, ``file:`` URIs, the busy test behind
every wait and retry, a new file created complete and owner-only (linked into place), an
existing one checked against the experimenter's permissions (write protection), and
:func:`read_only`, the read-only opening that works wherever the file lies."""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import sqlite3
import stat
import tempfile
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path

from experiment.errors import ExperimentError
from experiment.storage.processes import _process_start
from experiment.storage.schema import _TABLES, _UNIQUE_NUMBER, SCHEMA_VERSION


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
