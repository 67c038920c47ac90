"""``laughlab run`` refuses bad input before any window opens: one line, exit status 2."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from experiment.config import StudyConfig
from experiment.storage import StudyDatabase, open_participant

LAUGHLAB = Path(sys.executable).parent / "laughlab"


def laughlab(*args: object, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    command = [str(LAUGHLAB), *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=60, check=False, env=env)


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


def test_case02_a_participant_in_a_session_elsewhere_is_refused(
    quick_config: StudyConfig, tmp_path: Path, speech_folder: Path
) -> None:
    """A second session on the same participant (here a scripted one, running in real time)
    is refused before any window opens; nothing of it reaches the database."""
    database = tmp_path / "study.db"
    simulate = subprocess.Popen(
        [str(LAUGHLAB), "simulate", "--config", str(quick_config.path), "--participants", "1",
         "--db", str(database), "--cache", str(speech_folder), "--realtime"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and simulate.poll() is None:
            if database.exists():
                with sqlite3.connect(database, timeout=10) as connection:
                    row = connection.execute("SELECT session FROM leases").fetchone()
                if row is not None and row[0] is not None:
                    break
            time.sleep(0.05)
        assert simulate.poll() is None
        run = ["run", "--config", quick_config.path, "--participant", "sim-001", "--db", database]
        line = one_error_line(laughlab(*run, "--no-setup"))
        assert "'sim-001' is in a session right now" in line
        assert f"process {simulate.pid} on this computer" in line
        with sqlite3.connect(database, timeout=10) as connection:
            kinds = connection.execute("SELECT kind FROM sessions").fetchall()
        assert kinds == [("simulate",)]
    finally:
        simulate.send_signal(signal.SIGKILL)
        simulate.wait(timeout=10)


def test_case14_without_a_display_nothing_is_created(
    quick_config: StudyConfig, tmp_path: Path
) -> None:
    environment = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    database = tmp_path / "new.db"
    run = ["run", "--config", quick_config.path, "--participant", "P01", "--db", database]
    line = one_error_line(laughlab(*run, env=environment))
    assert "no display" in line
    assert not database.exists()
