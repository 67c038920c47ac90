"""The study database: durability settings, privacy, resume, redo and clear errors."""

from __future__ import annotations

import sqlite3
import stat
from pathlib import Path

import pytest

from experiment.config import StudyConfig
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.storage import (
    TIDY_COLUMNS,
    StudyDatabase,
    open_participant,
    response_rows,
    write_responses_csv,
)


def answer_trials(db: StudyDatabase, config: StudyConfig, participant: str, count: int) -> int:
    """Register (or resume) ``participant`` and answer ``count`` trials fully."""
    plan, start = open_participant(db, config, participant)
    session = db.start_session(participant, kind="test", start_position=start)
    for trial in plan.trials[start - 1 : start - 1 + count]:
        for index, item in enumerate(ITEMS):
            db.save_answer(session, participant, trial, item=item, rating=1 + index % 5, rt_s=1.5)
        db.finish_trial(participant, trial.position)
    done = db.resume_position(participant) == 5
    db.finish_session(session, participant, completed=done)
    return session


def test_durability_settings_and_owner_only_file(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_trials(db, french, "P01", 1)
        assert db.connection.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert db.connection.execute("PRAGMA synchronous").fetchone()[0] == 2  # FULL
        for file in tmp_path.iterdir():
            assert stat.S_IMODE(file.stat().st_mode) == 0o600, file.name
        assert {f.name for f in tmp_path.iterdir()} >= {"study.db", "study.db-wal"}


def test_an_existing_file_keeps_the_experimenter_s_permissions(
    tmp_path: Path, french: StudyConfig
) -> None:
    path = tmp_path / "study.db"
    StudyDatabase(path, study=french.name).close()
    path.chmod(0o660)  # shared with the lab's group on purpose
    StudyDatabase(path, study=french.name).close()
    assert stat.S_IMODE(path.stat().st_mode) == 0o660


def test_every_answer_is_committed_at_once(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    db = StudyDatabase(path, study=french.name)
    plan, _ = open_participant(db, french, "P01")
    session = db.start_session("P01", kind="test", start_position=1)
    db.save_answer(session, "P01", plan.trials[0], item="warm", rating=4, rt_s=2.0)
    other = sqlite3.connect(path)  # another reader sees it before anything else happens
    assert other.execute("SELECT item, rating FROM answers").fetchall() == [("warm", 4)]
    other.close()
    db.close()


def test_responses_view_has_the_tidy_columns(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_trials(db, french, "P01", 4)
        answer_trials(db, french, "P02", 2)
        rows = db.responses()
    columns = [d[0] for d in sqlite3.connect(path).execute("SELECT * FROM responses").description]
    assert tuple(columns) == TIDY_COLUMNS
    assert len(rows) == 36 + 18
    first = dict(zip(TIDY_COLUMNS, rows[0], strict=True))
    assert first["participant"] == "P01"
    assert first["condition"] == "SS"
    assert first["item"] == "funny"
    assert first["order"] == 1
    assert first["position"] == 1
    assert (first["role"], first["expression"]) == ("speaks", "smiles")
    second = [dict(zip(TIDY_COLUMNS, r, strict=True)) for r in rows if r[0] == "P02"]
    assert {r["order"] for r in second} == {2}
    assert [r["item"] for r in second[:9]] == list(ITEMS)


def test_the_analysis_reads_the_database(tmp_path: Path, french: StudyConfig) -> None:
    analysis = pytest.importorskip("analysis")
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        for number in range(1, 5):
            answer_trials(db, french, f"P{number:02d}", 4)
    frame = analysis.read_responses(path)
    assert len(frame) == 4 * 36
    assert set(frame["condition"]) == {"SS", "SL", "LS", "LL"}


def test_resume_keeps_the_order_and_starts_at_the_first_unanswered_trial(
    tmp_path: Path, french: StudyConfig
) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_trials(db, french, "P01", 4)
        answer_trials(db, french, "P02", 2)
        plan, start = open_participant(db, french, "P02")
        partial = plan.trials[2]
        session = db.start_session("P02", kind="test", start_position=start)
        db.save_answer(session, "P02", partial, item="funny", rating=3, rt_s=1.0)
    with StudyDatabase(path, study=french.name) as db:
        again, start = open_participant(db, french, "P02")
        assert start == 3
        assert again.conditions == plan.conditions
        assert again.number == 2
        assert db.answer_count() == 36 + 18  # the partial trial's answer is set aside
        redone = db.connection.execute("SELECT item, rating FROM answers_redone").fetchall()
        assert redone == [("funny", 3)]
        resumed = db.start_session("P02", kind="test", start_position=start)
        db.save_answer(resumed, "P02", partial, item="funny", rating=5, rt_s=1.0)
        db.save_answer(resumed, "P02", partial, item="funny", rating=4, rt_s=1.0)  # replaces
        assert db.answer_count() == 36 + 18 + 1
        with pytest.raises(ExperimentError, match="not participant 'P02''s current session"):
            db.save_answer(session, "P02", partial, item="warm", rating=5, rt_s=1.0)


def test_a_finished_participant_is_refused_unless_redone(
    tmp_path: Path, french: StudyConfig
) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_trials(db, french, "P01", 4)
        with pytest.raises(ExperimentError, match="'P01' has finished the study"):
            open_participant(db, french, "P01")
        _, start = open_participant(db, french, "P01", redo=True)
        assert start == 1
        assert db.answer_count() == 0
        moved = db.connection.execute("SELECT COUNT(*) FROM answers_redone").fetchone()[0]
        assert moved == 36


def test_bad_participant_id_is_refused(tmp_path: Path, french: StudyConfig) -> None:
    with (
        StudyDatabase(tmp_path / "study.db", study=french.name) as db,
        pytest.raises(ExperimentError, match=r"participant ID .* \('P 01'\)"),
    ):
        open_participant(db, french, "P 01")


def test_corrupted_database(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    path.write_bytes(b"this is not an SQLite file at all" * 100)
    with pytest.raises(ExperimentError, match=r"study.db: not a readable study database"):
        StudyDatabase(path, study=french.name)
    with pytest.raises(ExperimentError, match="not a readable study database"):
        response_rows(path)


def test_truncated_database(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_trials(db, french, "P01", 4)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    (tmp_path / "study.db-wal").unlink(missing_ok=True)
    with pytest.raises(ExperimentError, match=r"study.db: "):
        StudyDatabase(path, study=french.name)


def test_locked_database(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    StudyDatabase(path, study=french.name).close()
    holder = sqlite3.connect(path, isolation_level=None)
    holder.execute("BEGIN EXCLUSIVE")
    try:
        with pytest.raises(ExperimentError, match="locked by another program"):
            StudyDatabase(path, study=french.name, timeout_s=0.2)
    finally:
        holder.execute("ROLLBACK")
        holder.close()


def test_other_databases_are_refused(tmp_path: Path, french: StudyConfig) -> None:
    foreign = tmp_path / "foreign.db"
    connection = sqlite3.connect(foreign)
    connection.execute("CREATE TABLE songs (title TEXT)")
    connection.commit()
    connection.close()
    with pytest.raises(ExperimentError, match="not a laughlab study database"):
        StudyDatabase(foreign, study=french.name)
    with pytest.raises(ExperimentError, match="not a laughlab study database"):
        response_rows(foreign)
    ours = tmp_path / "ours.db"
    StudyDatabase(ours, study="riddles-en").close()
    with pytest.raises(ExperimentError, match="belongs to study 'riddles-en', not 'riddles-fr'"):
        StudyDatabase(ours, study=french.name)
    with pytest.raises(ExperimentError, match="no such folder"):
        StudyDatabase(tmp_path / "absent" / "study.db", study=french.name)


def test_csv_export(tmp_path: Path, french: StudyConfig) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study=french.name) as db:
        answer_trials(db, french, "P01", 4)
    out = tmp_path / "responses.csv"
    write_responses_csv(response_rows(path), out)
    lines = out.read_text(encoding="utf-8").splitlines()
    assert lines[0] == ",".join(TIDY_COLUMNS)
    assert len(lines) == 37
    assert lines[1].startswith("P01,SS,funny,1,1,1,speaks,smiles,")
