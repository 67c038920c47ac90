"""A study never loses or mixes answers (issue 15): real SQLite, real processes, a real second
writer. Each test names the case of the issue it covers (``case01`` …)."""

from __future__ import annotations

import hashlib
import os
import re
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.speech import SpeechCache
from experiment.storage import (
    StudyDatabase,
    open_participant,
    response_rows,
    write_responses_csv,
)

Cli = Callable[..., subprocess.CompletedProcess[str]]
PYTHON = sys.executable
LAUGHLAB = Path(sys.executable).parent / "laughlab"


def one_error_line(result: subprocess.CompletedProcess[str]) -> str:
    """The single ``laughlab: error: ...`` line of a refused command (exit status 2)."""
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("laughlab: error: "), result.stderr
    return lines[0]


def answer_all(db: StudyDatabase, config: StudyConfig, participant: str, trials: int = 4) -> None:
    plan, start = open_participant(db, config, participant)
    session = db.start_session(participant, kind="test", start_position=start)
    for trial in plan.trials[start - 1 : start - 1 + trials]:
        for index, item in enumerate(ITEMS):
            db.save_answer(session, participant, trial, item=item, rating=1 + index % 5, rt_s=1.0)
        db.finish_trial(participant, trial.position)
    db.finish_session(session, participant, completed=db.resume_position(participant) == 5)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def read(path: Path, query: str, parameters: tuple[object, ...] = ()) -> list[tuple[object, ...]]:
    """Rows of ``query``, read by a separate read-only connection."""
    try:
        connection = sqlite3.connect(f"{path.absolute().as_uri()}?mode=ro", uri=True, timeout=10)
    except sqlite3.OperationalError:  # not created yet
        return []
    try:
        return connection.execute(query, parameters).fetchall()
    except sqlite3.OperationalError:  # no schema yet
        return []
    finally:
        connection.close()


def simulate_command(
    script: Path, config: Path, db: Path, cache: SpeechCache, participants: int, *extra: str
) -> list[str]:
    return [
        str(script), "simulate", "--config", str(config), "--participants", str(participants),
        "--db", str(db), "--cache", str(cache.folder), *extra,
    ]  # fmt: skip


# --- case 1: export never overwrites the study database -------------------------------------


def test_case01_export_refuses_to_overwrite_the_study_database(
    tmp_path: Path, french: StudyConfig, cli: Cli
) -> None:
    db = tmp_path / "study.db"
    with StudyDatabase(db, study=french.name) as opened:
        answer_all(opened, french, "P01")
    before = digest(db)
    other = tmp_path / "other.db"
    with StudyDatabase(other, study="another") as opened:
        pass
    link = tmp_path / "link.csv"
    link.symlink_to(db)
    line = one_error_line(cli("export", db, "--out", db))  # the issue's own command
    assert "is the study database itself; the CSV would replace it" in line
    rows = response_rows(db)
    for out in (tmp_path / "study.db-wal", link, other):
        with pytest.raises(ExperimentError, match="replace"):
            write_responses_csv(rows, out, database=db)
    assert digest(db) == before
    assert len(read(db, "SELECT * FROM answers")) == 36
    assert read(other, "SELECT value FROM meta WHERE key = 'study'") == [("another",)]


# --- case 2: one participant, one session at a time -------------------------------------------


def test_case02_two_simulations_of_one_participant_one_is_refused_and_nothing_mixes(
    *, tmp_path: Path, studies: Path, speech_cache: SpeechCache, laughlab_script: Path
) -> None:
    db, config = tmp_path / "study.db", studies / "riddles-fr.toml"
    command = simulate_command(laughlab_script, config, db, speech_cache, 1, "--realtime")
    first, second = (
        subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    )
    try:
        deadline = time.monotonic() + 30
        while first.poll() is None and second.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        refused, running = (first, second) if first.poll() is not None else (second, first)
        assert refused.poll() is not None, "neither session was refused"
        stdout, stderr = refused.communicate(timeout=10)
        result = subprocess.CompletedProcess(command, refused.returncode, stdout, stderr)
        line = one_error_line(result)
        assert "'sim-001' is in a session right now" in line, line
        assert f"process {running.pid} on this computer" in line, line
        assert running.poll() is None  # the first session goes on
        sessions = read(db, "SELECT id FROM sessions")
        assert len(sessions) == 1  # the refused one wrote no session
    finally:
        for process in (first, second):
            if process.poll() is None:
                process.send_signal(signal.SIGKILL)
            process.wait(timeout=10)
    # The killed session's lease is taken over by the resume, which completes the participant.
    resume = subprocess.run(
        simulate_command(laughlab_script, config, db, speech_cache, 1),
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert resume.returncode == 0, resume.stderr
    rows = read(db, "SELECT position, item, session FROM answers")
    assert len(rows) == 36
    for position in range(1, 5):  # each trial's answers come from one session
        assert len({session for p, _, session in rows if p == position}) == 1
    assert read(db, "SELECT COUNT(*) FROM leases") == [(0,)]


def test_case02_the_lease_at_storage_level(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    first, second = (StudyDatabase(path, study=french.name) for _ in range(2))
    plan, start = open_participant(first, french, "P01")
    session = first.start_session("P01", kind="test", start_position=start)
    with pytest.raises(ExperimentError, match="'P01' is in a session right now"):
        open_participant(second, french, "P01")
    with pytest.raises(ExperimentError, match="no longer holds participant 'P01'"):
        second.save_answer(session, "P01", plan.trials[0], item="warm", rating=5, rt_s=1.0)
    open_participant(second, french, "P02")  # another participant meanwhile: fine
    first.save_answer(session, "P01", plan.trials[0], item="warm", rating=2, rt_s=1.0)
    first.close()  # gives the lease back
    again, start = open_participant(second, french, "P01")
    assert (again.conditions, start) == (plan.conditions, 1)
    second.close()
    # A crashed holder (killed: its process is gone, its lease row stays) is taken over.
    crash = textwrap.dedent(
        """
        import os, sys
        from experiment.config import load_config
        from experiment.storage import StudyDatabase, open_participant
        config = load_config(sys.argv[1])
        open_participant(StudyDatabase(sys.argv[2], study=config.name), config, "P01")
        os._exit(0)
        """
    )
    subprocess.run([PYTHON, "-c", crash, str(french.path), str(path)], check=True)
    assert [row[0] for row in read(path, "SELECT participant FROM leases")] == ["P01"]
    with StudyDatabase(path, study=french.name) as third:
        open_participant(third, french, "P01")


# --- case 3: another program holding the lock does not end a session --------------------------

HOLDER = textwrap.dedent(
    """
    import sqlite3, sys, time
    path, threshold, hold = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    uri = "file:" + path + "?mode=ro"
    while True:
        try:
            reader = sqlite3.connect(uri, uri=True)
            count = reader.execute("SELECT COUNT(*) FROM answers").fetchone()[0]
            reader.close()
        except sqlite3.OperationalError:
            count = 0
        if count >= threshold:
            break
        time.sleep(0.005)
    holder = sqlite3.connect(path, isolation_level=None, timeout=30)
    holder.execute("BEGIN IMMEDIATE")
    locked = holder.execute("SELECT COUNT(*) FROM answers").fetchone()[0]
    print(locked, flush=True)
    time.sleep(hold)
    after = holder.execute("SELECT COUNT(*) FROM answers").fetchone()[0]
    holder.execute("COMMIT")
    print(after, flush=True)
    """
)


def test_case03_a_second_writer_holding_the_lock_mid_session_loses_nothing(
    *, tmp_path: Path, studies: Path, speech_cache: SpeechCache, laughlab_script: Path
) -> None:
    db, config = tmp_path / "study.db", studies / "riddles-fr.toml"
    holder = subprocess.Popen(
        [PYTHON, "-c", HOLDER, str(db), "20", "2.5"], stdout=subprocess.PIPE, text=True
    )
    simulate = subprocess.run(
        simulate_command(laughlab_script, config, db, speech_cache, 2),
        capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    output, _ = holder.communicate(timeout=60)
    assert holder.returncode == 0
    assert simulate.returncode == 0, simulate.stderr
    locked, after = (int(v) for v in output.split())
    assert 20 <= locked == after < 2 * 36  # the lock was held mid-run, for 2.5 s (> 2 s,
    # the lock timeout that made laughlab 0.1 crash)
    assert len(read(db, "SELECT * FROM answers")) == 2 * 36
    assert read(db, "SELECT COUNT(*) FROM participants WHERE finished_at IS NOT NULL") == [(2,)]


def test_case03_a_lock_held_too_long_is_one_clear_error(
    tmp_path: Path, french: StudyConfig
) -> None:
    path = tmp_path / "study.db"
    db = StudyDatabase(path, study=french.name, timeout_s=0.5)
    plan, start = open_participant(db, french, "P01")
    session = db.start_session("P01", kind="test", start_position=start)
    holder = sqlite3.connect(path, isolation_level=None)
    holder.execute("BEGIN IMMEDIATE")
    try:
        with pytest.raises(ExperimentError, match=r"stayed locked by another program for 0.5 s"):
            db.save_answer(session, "P01", plan.trials[0], item="warm", rating=5, rt_s=1.0)
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    db.save_answer(session, "P01", plan.trials[0], item="warm", rating=5, rt_s=1.0)
    assert db.answer_count() == 1
    db.close()


# --- case 12: participant numbers are unique, even when registered at once ----------------------

REGISTER = textwrap.dedent(
    """
    import sys, time
    from experiment.config import load_config
    from experiment.storage import StudyDatabase, open_participant
    config, path, participant = load_config(sys.argv[1]), sys.argv[2], sys.argv[3]
    at = float(sys.argv[4])
    db = StudyDatabase(path, study=config.name)
    time.sleep(max(0.0, at - time.time()))
    plan, _ = open_participant(db, config, participant)
    print(plan.number, plan.order)
    db.close()
    """
)


def test_case12_participants_registered_at_once_get_distinct_numbers_and_orders(
    tmp_path: Path, studies: Path, french: StudyConfig
) -> None:
    path = tmp_path / "study.db"
    StudyDatabase(path, study=french.name).close()
    start_at = time.time() + 2.0
    processes = [
        subprocess.Popen(
            [
                PYTHON,
                "-c",
                REGISTER,
                str(studies / "riddles-fr.toml"),
                str(path),
                f"P{k}",
                str(start_at),
            ],
            stdout=subprocess.PIPE,
            text=True,
        )
        for k in range(1, 7)
    ]
    outputs = [process.communicate(timeout=60)[0] for process in processes]
    assert all(process.returncode == 0 for process in processes)
    numbers = sorted(int(output.split()[0]) for output in outputs)
    assert numbers == [1, 2, 3, 4, 5, 6]
    stored = read(path, "SELECT number, order_number FROM participants ORDER BY number")
    assert stored == [(n, n) for n in range(1, 7)]
    connection = sqlite3.connect(path)
    with pytest.raises(sqlite3.IntegrityError, match="UNIQUE"):
        connection.execute("INSERT INTO participants VALUES ('P9', 1, 1, 'now', NULL)")
    connection.close()


def test_case12_an_old_database_with_a_shared_number_is_one_clear_error(
    tmp_path: Path, french: StudyConfig
) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        open_participant(db, french, "P01")
    connection = sqlite3.connect(path)  # as laughlab 0.1 left it: no UNIQUE, two number 1
    connection.execute("DROP INDEX participants_number")
    connection.execute("UPDATE meta SET value = '1' WHERE key = 'schema'")
    connection.execute("INSERT INTO participants VALUES ('P02', 1, 1, 'now', NULL)")
    connection.commit()
    connection.close()
    with pytest.raises(ExperimentError, match=r"participants P01, P02 share number 1"):
        StudyDatabase(path, study=french.name)


def test_case12_a_version_1_database_is_upgraded(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_all(db, french, "P01", trials=2)
    connection = sqlite3.connect(path)
    connection.execute("DROP INDEX participants_number")
    connection.execute("DROP TABLE leases")
    connection.execute("UPDATE meta SET value = '1' WHERE key = 'schema'")
    connection.commit()
    connection.close()
    with StudyDatabase(path, study=french.name) as db:
        _, start = open_participant(db, french, "P01")
        assert start == 3
    assert read(path, "SELECT value FROM meta WHERE key = 'schema'") == [("2",)]
    assert os.path.getsize(path) > 0


# --- case 5: any file name ---------------------------------------------------------------------

ODD_NAME = "pilot#2 ?%41.db"
"""A database name with the characters a ``file:`` URI gives meaning to."""


def rated_study(
    path: Path, config: StudyConfig, participants: int
) -> dict[tuple[str, int, str], int]:
    """``participants`` who answered every trial, with seeded ratings (returned)."""
    import numpy as np

    rng = np.random.default_rng(15)
    ratings = {}
    with StudyDatabase(path, study=config.name) as db:
        for number in range(1, participants + 1):
            participant = f"P{number:02d}"
            plan, start = open_participant(db, config, participant)
            session = db.start_session(participant, kind="test", start_position=start)
            for trial in plan.trials:
                for item in ITEMS:
                    rating = int(rng.integers(1, 6))
                    db.save_answer(session, participant, trial, item=item, rating=rating, rt_s=1.0)
                    ratings[participant, trial.position, item] = rating
                db.finish_trial(participant, trial.position)
            db.finish_session(session, participant, completed=True)
    return ratings


@pytest.fixture(scope="module")
def analyzed(
    tmp_path_factory: pytest.TempPathFactory, french: StudyConfig
) -> tuple[Path, subprocess.CompletedProcess[str]]:
    """A study in a file with an odd name, and ``laughlab analyze`` run on it (once), with a
    home folder of its own."""
    folder = tmp_path_factory.mktemp("odd")
    rated_study(folder / ODD_NAME, french, 8)
    home = folder / "home"  # where matplotlib would write its cache
    home.mkdir()
    environment = {k: v for k, v in os.environ.items() if not k.startswith(("XDG_", "MPL"))}
    environment["HOME"] = str(home)
    command = [str(LAUGHLAB), "analyze", str(folder / ODD_NAME), "--out", str(folder / "report")]
    result = subprocess.run(
        command, capture_output=True, text=True, timeout=300, check=False, env=environment
    )
    return folder, result


def test_case05_a_database_named_with_uri_characters_is_exported_and_analyzed(
    analyzed: tuple[Path, subprocess.CompletedProcess[str]], cli: Cli
) -> None:
    folder, analysis_run = analyzed
    assert analysis_run.returncode == 0, analysis_run.stderr
    export = cli("export", folder / ODD_NAME, "--out", folder / "out #1.csv")
    assert export.returncode == 0, export.stderr
    assert len((folder / "out #1.csv").read_text(encoding="utf-8").splitlines()) == 1 + 8 * 36
    leftovers = {p.name for p in folder.iterdir()} - {"report", "out #1.csv", "home"}
    assert all(name.startswith(ODD_NAME) for name in leftovers), leftovers  # no stray "pilot"


# --- case 6: a read-only folder ----------------------------------------------------------------


def as_unprivileged(command: list[str]) -> list[str]:
    """``command`` run by a user that file permissions apply to (root ignores them)."""
    if os.geteuid() != 0:
        return command
    import shutil

    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("running as root without setpriv: a read-only folder cannot be tried")
    wrapped = [setpriv, "--reuid=65534", "--regid=65534", "--clear-groups", *command]
    probe = subprocess.run([*wrapped[:-len(command)], PYTHON, "-c", "import experiment"],
                           capture_output=True, check=False)  # fmt: skip
    if probe.returncode != 0:
        pytest.skip("the unprivileged user cannot run this checkout")
    return wrapped


@pytest.mark.parametrize("state", ["closed", "copied-without-shm"])
def test_case06_a_database_in_a_read_only_folder_is_exported_and_analyzed(
    state: str, french: StudyConfig, laughlab_script: Path
) -> None:
    import shutil
    import tempfile

    base = Path(tempfile.mkdtemp(prefix="laughlab-ro-"))
    folder, out = base / "data", base / "out"
    try:
        base.chmod(0o755)
        folder.mkdir()
        out.mkdir(mode=0o777)
        out.chmod(0o777)
        db = folder / "study.db"
        expected = rated_study(db, french, 2)["P01", 1, "funny"]
        assert not Path(f"{db}-wal").exists()
        if state == "copied-without-shm":  # an answer changed in the WAL only, no -shm file
            expected = expected % 5 + 1
            change = (
                "import os, sqlite3, sys; c = sqlite3.connect(sys.argv[1]);"
                " c.execute('PRAGMA wal_autocheckpoint=0');"
                " c.execute(\"UPDATE answers SET rating = rating % 5 + 1 WHERE participant = 'P01'"
                " AND position = 1 AND item = 'funny'\"); c.commit(); os._exit(0)"
            )
            subprocess.run([PYTHON, "-c", change, str(db)], check=True)
            Path(f"{db}-shm").unlink()
            assert Path(f"{db}-wal").stat().st_size > 0
        for path in folder.iterdir():
            path.chmod(0o644)
        folder.chmod(0o555)
        before = sorted(p.name for p in folder.iterdir())
        export = subprocess.run(
            as_unprivileged([str(laughlab_script), "export", str(db), "--out", str(out / "r.csv")]),
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
        assert export.returncode == 0, export.stderr
        lines = (out / "r.csv").read_text(encoding="utf-8").splitlines()
        assert len(lines) == 1 + 2 * 36
        first = next(line for line in lines if line.startswith("P01,") and ",funny," in line)
        assert first.split(",")[3] == str(expected)
        code = (
            "import sys, analysis; f = analysis.read_responses(sys.argv[1]);"
            " print(len(f), int(f[(f.participant == 'P01') & (f.item == 'funny')].rating.iloc[0]))"
        )
        analysis_run = subprocess.run(
            as_unprivileged([PYTHON, "-c", code, str(db)]),
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
        assert analysis_run.returncode == 0, analysis_run.stderr
        assert analysis_run.stdout.split() == [str(2 * 36), str(expected)]
        assert sorted(p.name for p in folder.iterdir()) == before  # nothing written there
    finally:
        for path in (base, folder, out):
            if path.exists():
                path.chmod(0o755)
        shutil.rmtree(base, ignore_errors=True)


# --- case 7: the experimenter's permissions ----------------------------------------------------


def test_case07_permissions_are_respected_and_new_databases_are_private(
    *, tmp_path: Path, studies: Path, speech_cache: SpeechCache, laughlab_script: Path,
    french: StudyConfig,
) -> None:  # fmt: skip
    config = studies / "riddles-fr.toml"
    new = tmp_path / "new.db"
    with StudyDatabase(new, study=french.name) as db:
        answer_all(db, french, "P01", trials=1)
        for path in tmp_path.iterdir():
            assert path.stat().st_mode & 0o777 == 0o600, path.name
    protected = tmp_path / "protected.db"
    with StudyDatabase(protected, study=french.name) as db:
        answer_all(db, french, "P01", trials=2)
    protected.chmod(0o444)
    before = digest(protected)
    command = simulate_command(laughlab_script, config, protected, speech_cache, 1)
    refused = subprocess.run(command, capture_output=True, text=True, timeout=60, check=False)
    line = one_error_line(refused)
    assert "write-protected (mode 0444)" in line
    assert digest(protected) == before
    assert protected.stat().st_mode & 0o777 == 0o444
    shared = tmp_path / "shared.db"
    StudyDatabase(shared, study=french.name).close()
    shared.chmod(0o660)
    command = simulate_command(laughlab_script, config, shared, speech_cache, 1)
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    assert shared.stat().st_mode & 0o777 == 0o660
    assert len(read(shared, "SELECT * FROM answers")) == 36


# --- case 11: the main file alone holds every finished trial -----------------------------------


def test_case11_after_a_kill_the_main_file_alone_holds_the_finished_trials(
    *, tmp_path: Path, studies: Path, speech_cache: SpeechCache, laughlab_script: Path
) -> None:
    import shutil

    db = tmp_path / "study.db"
    command = simulate_command(laughlab_script, studies / "riddles-fr.toml", db, speech_cache, 3)
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    finished = 0
    deadline = time.monotonic() + 60
    while process.poll() is None and time.monotonic() < deadline and finished < 6:
        rows = read(db, "SELECT COUNT(*) FROM trials WHERE finished_at IS NOT NULL")
        finished = int(rows[0][0]) if rows else 0
        time.sleep(0.005)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=10)
    assert 6 <= finished < 12
    alone = tmp_path / "copy" / "study.db"
    alone.parent.mkdir()
    shutil.copyfile(db, alone)  # the main file only, as a careless backup copies it
    rows = response_rows(alone)
    assert len(rows) >= 9 * (finished - 1)


# --- case 10: participant data stays private and inert -----------------------------------------


def test_case10_exports_are_owner_only_and_formulas_are_inert(
    tmp_path: Path, study_file: Callable[..., Path], cli: Cli
) -> None:
    from experiment.config import load_config

    config = load_config(study_file(replace={'id = "jonathan"': 'id = "=HYPERLINK(1)"'}))
    db = tmp_path / "study.db"
    with StudyDatabase(db, study=config.name) as opened:
        for participant in ("P01", "P02"):
            answer_all(opened, config, participant)
    out = tmp_path / "responses.csv"
    assert cli("export", db, "--out", out).returncode == 0
    assert out.stat().st_mode & 0o777 == 0o600
    text = out.read_text(encoding="utf-8")
    assert ",'=HYPERLINK(1)," in text
    assert ",=HYPERLINK" not in text
    line = one_error_line(cli("simulate", "--config", config.path, "--participants", "1",
                              "--db", db, "--seed", "-1"))  # fmt: skip
    assert "--seed" in line
    from experiment.ids import check_participant_id

    with pytest.raises(ExperimentError, match="not starting with '-'"):
        check_participant_id("-P01")


def test_case10_analysis_outputs_are_owner_only(
    analyzed: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    folder, analysis_run = analyzed
    assert analysis_run.returncode == 0, analysis_run.stderr
    report = folder / "report"
    assert report.stat().st_mode & 0o777 == 0o700
    modes = {path.name: path.stat().st_mode & 0o777 for path in report.iterdir()}
    assert "report.html" in modes
    assert set(modes.values()) == {0o600}, modes


# --- case 14: small things that were tracebacks or wrong messages ------------------------------


def test_case14_an_empty_file_is_not_taken_for_a_new_study(
    tmp_path: Path, studies: Path, cli: Cli
) -> None:
    empty = tmp_path / "empty.db"
    empty.touch()
    line = one_error_line(
        cli("simulate", "--config", studies / "riddles-fr.toml", "--participants", "1",
            "--db", empty)
    )  # fmt: skip
    assert "an empty file, not a study database" in line
    assert empty.stat().st_size == 0


def test_case14_a_damaged_database_is_described_in_words(
    tmp_path: Path, french: StudyConfig, cli: Cli
) -> None:
    db = tmp_path / "study.db"
    rated_study(db, french, 4)
    data = bytearray(db.read_bytes())
    (root,) = read(
        db, "SELECT rootpage FROM sqlite_master WHERE name = 'sqlite_autoindex_answers_1'"
    )
    page = 4096 * (int(root[0]) - 1)  # type: ignore[call-overload]
    data[page + 2000 : page + 4096] = b"A" * 2096
    db.write_bytes(bytes(data))
    line = one_error_line(
        cli("simulate", "--config", french.path, "--participants", "1", "--db", db)
    )
    assert "the study database is damaged (On tree page" in line
    assert "('" not in line


def test_case14_export_to_a_folder_or_a_missing_folder_leaves_nothing(
    tmp_path: Path, french: StudyConfig, cli: Cli
) -> None:
    db = tmp_path / "study.db"
    with StudyDatabase(db, study=french.name) as opened:
        answer_all(opened, french, "P01", trials=1)
    (tmp_path / "folder").mkdir()
    line = one_error_line(cli("export", db, "--out", tmp_path / "folder"))
    assert "is a folder" in line
    assert ".tmp" not in line
    line = one_error_line(cli("export", db, "--out", tmp_path / "absent" / "r.csv"))
    assert "no such folder" in line
    assert list((tmp_path / "folder").iterdir()) == []
    assert not any(p.name.endswith(".tmp") for p in tmp_path.iterdir())


def test_case14_a_long_participant_id_is_cut_in_the_message(studies: Path, cli: Cli) -> None:
    participant = "x" * 10000
    line = one_error_line(
        cli("run", "--config", studies / "riddles-fr.toml", f"--participant={participant}")
    )
    assert len(line) < 300
    assert "(10000 characters)" in line


# --- case 9: one design per database -----------------------------------------------------------

TWO_ORDERS = '[["SS", "LS", "SL", "LL"], ["LL", "SL", "LS", "SS"]]'


@pytest.mark.parametrize(
    ("replace", "change"),
    [
        ({'id = "jonathan"': 'id = "jaune"'}, "riddle 'jonathan' removed, riddle 'jaune' added"),
        ({'answer = "Jonathan !"': 'answer = "Jonathan ?"'}, "riddle 'jonathan' answer changed"),
        ({'riddles = "rotate"': 'riddles = "fixed"'}, "orders.riddles changed"),
        ({"[orders]\n": f"[orders]\nlist = {TWO_ORDERS}\n"}, "orders.list changed"),
        (
            {"Avez-vous trouvé drôle la devinette du personnage ?": "Était-ce drôle ?"},
            "questionnaire item 'funny' changed",
        ),
    ],
)
def test_case09_a_session_under_a_changed_design_is_refused_naming_the_change(
    tmp_path: Path, study_file: Callable[..., Path], replace: dict[str, str], change: str
) -> None:
    from experiment.config import load_config

    config = load_config(study_file())
    db = tmp_path / "study.db"
    with StudyDatabase(db, study=config.name) as opened:
        answer_all(opened, config, "P01", trials=2)
    changed = load_config(study_file(replace=replace))
    with StudyDatabase(db, study=changed.name) as opened:
        for participant in ("P02", "P01"):  # neither a new participant nor a resume
            with pytest.raises(ExperimentError, match=re.escape(change)):
                open_participant(opened, changed, participant)
        assert opened.participant("P02") is None
    with StudyDatabase(db, study=config.name) as opened:  # the change undone: on it goes
        open_participant(opened, config, "P02")


def test_case09_simulate_refuses_a_changed_riddle_in_one_line(
    tmp_path: Path, study_file: Callable[..., Path], french: StudyConfig, cli: Cli
) -> None:
    db = tmp_path / "study.db"
    with StudyDatabase(db, study=french.name) as opened:
        answer_all(opened, french, "P01")
    changed = study_file(replace={'answer = "Jonathan !"': 'answer = "Jonathan ?"'})
    line = one_error_line(cli("simulate", "--config", changed, "--participants", "2", "--db", db))
    assert "the study's design changed since its 1 participant(s) started" in line
    assert "riddle 'jonathan' answer changed" in line
    assert "new name" in line
    assert len(read(db, "SELECT * FROM participants")) == 1


# --- case 8: a study file is checked whole before the first trial ------------------------------


@pytest.mark.parametrize(
    ("replace", "message"),
    [
        ({"voices = [": "voices = [] #"}, "simulation.voices must hold at least 1 string(s)"),
        ({"smile_s = 2.5": "smile_s = 1e308"}, "agent.smile_s must be at most 60 (1e+308)"),
        ({"timeout_s = 60.0": "timeout_s = 1e308"}, "listener.timeout_s must be at most 600"),
        (
            {"[orders]\n": '[orders.participants]\n"../../etc" = 1\n[orders]\n'},
            "orders.participants.'../../etc': participant ID must be",
        ),
        ({'voice = "fr+f3"': 'voice = "zz+f3"'}, "voice.voice: espeak-ng has no voice 'zz+f3'"),
    ],
)
def test_case08_what_a_session_needs_is_checked_in_one_line(
    study_file: Callable[..., Path], replace: dict[str, str], message: str
) -> None:
    from experiment.check import check_study
    from experiment.config import load_config

    with pytest.raises(ExperimentError, match=re.escape(message)):
        check_study(load_config(study_file(replace=replace)), simulation=True)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"\x00\x01\x02\xff binary", "a binary file, not a TOML study configuration"),
        ('[study]\nname = "é"\n'.encode("utf-16"), "UTF-16 text; save the study configuration"),
        ('[study]\nname = "é"\n'.encode("latin-1"), "not UTF-8 text (byte 0xe9 at offset 16)"),
    ],
)
def test_case08_a_study_file_that_is_not_utf8_toml(
    tmp_path: Path, content: bytes, message: str, cli: Cli
) -> None:
    path = tmp_path / "study.toml"
    path.write_bytes(content)
    line = one_error_line(cli("check", path))
    assert message in line


def test_case08_bad_voices_and_laughs_stop_orders_and_simulate_before_anything(
    tmp_path: Path, study_file: Callable[..., Path], cli: Cli
) -> None:
    garbage = tmp_path / "garbage.json"
    garbage.write_bytes(b"\x7fELF\x02\x01 not a laugh")
    laugh = next(line for line in study_file().read_text().splitlines() if "speaks_laugh" in line)
    broken = study_file(replace={laugh: f'speaks_laugh = "{garbage}"'})
    line = one_error_line(cli("orders", "--config", broken))
    assert "agent.speaks_laugh" in line
    assert "garbage.json" in line
    voiceless = study_file(replace={"voices = [": 'voices = ["zz", '})
    db = tmp_path / "study.db"
    line = one_error_line(cli("simulate", "--config", voiceless, "--participants", "1", "--db", db))
    assert "simulation.voices: espeak-ng has no voice 'zz'" in line
    assert not db.exists()  # refused before the first trial: nothing was created
    report = cli("check", study_file(), "--db", db)
    assert report.returncode == 0, report.stderr
    assert report.stdout.splitlines()[-1] == "ok: a session of this study can start"


# --- case 14: a damaged speech-cache entry; case 15: files outside --out and --db --------------


def test_case14_a_damaged_speech_cache_entry_is_spoken_again(tmp_path: Path) -> None:
    cache = SpeechCache(tmp_path / "speech")
    first = cache.speak("Bonjour !", voice="fr", rate=150)
    (entry,) = (tmp_path / "speech").glob("*.json")
    for damaged in ("{}", "[]", '{"sample_rate": "x", "phonemes": 3}'):
        entry.write_text(damaged, encoding="utf-8")
        again = cache.speak("Bonjour !", voice="fr", rate=150)  # spoken again, stored again
        assert abs(again.duration_s - first.duration_s) < 0.01
        assert "sample_rate" in entry.read_text(encoding="utf-8")


def test_case15_the_speech_cache_is_private_and_bounded(tmp_path: Path) -> None:
    folder = tmp_path / "speech"
    cache = SpeechCache(folder, max_bytes=250_000)
    texts = [f"Devinette numéro {n}, écoutez bien." for n in range(6)]
    for text in texts:
        cache.speak(text, voice="fr", rate=150)
    sizes = [path.stat().st_size for path in folder.iterdir()]
    assert 0 < sum(sizes) <= 250_000
    assert folder.stat().st_mode & 0o777 == 0o700
    assert {path.stat().st_mode & 0o777 for path in folder.iterdir()} == {0o600}
    assert len(list(folder.glob("*.npy"))) < len(texts)  # the oldest went
    newest = SpeechCache(folder, max_bytes=250_000)
    start = time.perf_counter()
    newest.speak(texts[-1], voice="fr", rate=150)  # the last one stayed: read, not spoken
    assert time.perf_counter() - start < 0.5


def test_case15_simulate_and_analyze_write_nothing_outside_their_files(
    tmp_path: Path,
    studies: Path,
    analyzed: tuple[Path, subprocess.CompletedProcess[str]],
) -> None:
    home, temporary, cache = tmp_path / "home", tmp_path / "tmp", tmp_path / "xdg-cache"
    for folder in (home, temporary):
        folder.mkdir()
    environment = {
        k: v for k, v in os.environ.items() if not k.startswith(("XDG_", "PULSE_", "MPL"))
    }
    environment |= {"HOME": str(home), "TMPDIR": str(temporary), "XDG_CACHE_HOME": str(cache)}
    db = tmp_path / "study.db"
    command = [str(LAUGHLAB), "simulate", "--config", str(studies / "riddles-fr.toml"),
               "--participants", "1", "--db", str(db)]  # fmt: skip
    done = subprocess.run(
        command, capture_output=True, text=True, timeout=180, check=False, env=environment
    )
    assert done.returncode == 0, done.stderr
    assert list(home.iterdir()) == []  # no ~/.config/pulse
    assert list(temporary.iterdir()) == []  # no pulse-* folder
    speech = cache / "laughlab" / "speech"
    assert speech.stat().st_mode & 0o777 == 0o700
    assert {p.stat().st_mode & 0o777 for p in speech.iterdir()} == {0o600}
    folder, analysis_run = analyzed
    assert analysis_run.returncode == 0, analysis_run.stderr
    assert [p.name for p in (folder / "home").iterdir()] == [".cache"]
    assert [p.name for p in (folder / "home" / ".cache").iterdir()] == ["laughlab"]
