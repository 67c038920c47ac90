"""``laughlab run`` refuses bad input before any window opens: one line, exit status 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from experiment.config import StudyConfig
from experiment.storage import StudyDatabase, open_participant

LAUGHLAB = Path(sys.executable).parent / "laughlab"


def laughlab(*args: object) -> subprocess.CompletedProcess[str]:
    command = [str(LAUGHLAB), *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=60, check=False)


def one_error_line(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("laughlab: error: ")
    assert "Traceback" not in result.stderr
    return lines[0]


def test_bad_participant_id(quick_config: StudyConfig, tmp_path: Path) -> None:
    line = one_error_line(
        laughlab(
            "run",
            "--config",
            quick_config.path,
            "--participant",
            "P 01!",
            "--db",
            tmp_path / "s.db",
        )
    )
    assert "'P 01!'" in line


def test_missing_study_file(tmp_path: Path) -> None:
    line = one_error_line(
        laughlab("run", "--config", tmp_path / "none.toml", "--participant", "P1")
    )
    assert "none.toml" in line


def test_bad_window_size(quick_config: StudyConfig) -> None:
    line = one_error_line(
        laughlab("run", "--config", quick_config.path, "--participant", "P1", "--size", "big")
    )
    assert "'big'" in line


def test_finished_participant_is_refused(quick_config: StudyConfig, tmp_path: Path) -> None:
    database = tmp_path / "study.db"
    with StudyDatabase(database, study=quick_config.name) as db:
        open_participant(db, quick_config, "P07")
        session = db.start_session("P07", kind="desktop", start_position=1)
        db.finish_session(session, "P07", completed=True)
    line = one_error_line(
        laughlab("run", "--config", quick_config.path, "--participant", "P07", "--db", database)
    )
    assert "'P07'" in line
    assert "--redo" in line


@pytest.mark.parametrize("flag", ["--help"])
def test_help_names_the_keys(flag: str) -> None:
    result = laughlab("run", flag)
    assert result.returncode == 0
    assert "Ctrl+R" in result.stdout
