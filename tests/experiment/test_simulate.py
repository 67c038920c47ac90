"""Scripted participants: whole studies, determinism, resume after kill -9, export, analysis."""

from __future__ import annotations

import json
import signal
import sqlite3
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from experiment.config import StudyConfig
from experiment.simulate import simulate_study
from experiment.speech import SpeechCache
from experiment.storage import TIDY_COLUMNS, StudyDatabase

Cli = Callable[..., subprocess.CompletedProcess[str]]


def answers(path: Path) -> dict[tuple[str, int, str], int]:
    """Committed answers as {(participant, position, item): rating}, read by another process."""
    if not path.exists():
        return {}
    connection = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
    try:
        rows = connection.execute("SELECT participant, position, item, rating FROM answers")
        return {(p, position, item): rating for p, position, item, rating in rows}
    except sqlite3.OperationalError:  # killed before the schema was committed
        return {}
    finally:
        connection.close()


def test_a_simulated_study_has_the_model_s_condition_effects(
    tmp_path: Path, french: StudyConfig, speech_cache: SpeechCache
) -> None:
    with StudyDatabase(tmp_path / "study.db", study=french.name) as db:
        summaries = simulate_study(french, db, 16, cache=speech_cache, seed=7)
        rows = [dict(zip(TIDY_COLUMNS, row, strict=True)) for row in db.responses()]
    assert len(rows) == 16 * 36
    assert [s.participant for s in summaries] == [f"sim-{n:03d}" for n in range(1, 17)]
    latencies = [latency for s in summaries for latency in s.latencies]
    assert len(latencies) == 16 * 2  # two listening trials each
    assert all(0 < latency < 1.0 for latency in latencies)

    def mean(item: str, condition: str) -> float:
        return float(
            np.mean([r["rating"] for r in rows if (r["item"], r["condition"]) == (item, condition)])
        )

    assert mean("warm", "LL") > mean("warm", "LS") + 0.4
    assert mean("cold", "LS") > mean("cold", "LL") + 0.4
    assert mean("agent_liking", "SL") > mean("agent_liking", "SS")


def test_the_same_seed_gives_the_same_answers(
    tmp_path: Path, english: StudyConfig, speech_cache: SpeechCache
) -> None:
    ratings = []
    for name in ("a.db", "b.db"):
        with StudyDatabase(tmp_path / name, study=english.name) as db:
            simulate_study(english, db, 2, cache=speech_cache, seed=3)
        ratings.append(answers(tmp_path / name))
    assert ratings[0] == ratings[1]
    assert len(ratings[0]) == 72


def test_kill_minus_nine_loses_nothing_and_the_rerun_completes(
    *,
    tmp_path: Path,
    studies: Path,
    speech_cache: SpeechCache,
    rng: np.random.Generator,
    cli: Cli,
    laughlab_script: Path,
) -> None:
    participants, db = 6, tmp_path / "study.db"
    total = participants * 36
    command = [
        str(laughlab_script), "simulate", "--config", str(studies / "riddles-fr.toml"),
        "--participants", str(participants), "--db", str(db), "--cache", str(speech_cache.folder),
    ]  # fmt: skip
    committed: dict[tuple[str, int, str], int] = {}
    kills = 0
    for attempt in range(4):
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if attempt == 0:  # a random moment, possibly before the database exists
            time.sleep(rng.uniform(0.2, 1.2))
        else:  # a random point of progress, between two answers or in the middle of a trial
            threshold = len(committed) + int(rng.integers(1, 40))
            deadline = time.monotonic() + 60
            while process.poll() is None and time.monotonic() < deadline:
                if len(answers(db)) >= threshold:
                    break
                time.sleep(0.002)
        if process.poll() is None:
            process.send_signal(signal.SIGKILL)
            kills += 1
        process.wait(timeout=30)
        now = answers(db)
        assert all(now.get(key) == rating for key, rating in committed.items())  # nothing lost
        committed = now
    assert kills >= 3
    assert 0 < len(committed) < total
    final = cli(*command[1:])
    assert final.returncode == 0, final.stderr
    result = answers(db)
    assert len(result) == total
    assert all(result[key] == rating for key, rating in committed.items())
    connection = sqlite3.connect(db)
    rows = connection.execute("SELECT participant, position, item FROM responses").fetchall()
    assert len(rows) == len(set(rows)) == total
    finished = connection.execute("SELECT COUNT(*) FROM participants WHERE finished_at IS NOT NULL")
    assert finished.fetchone()[0] == participants
    connection.close()


def test_simulate_export_and_analyze_commands(
    tmp_path: Path, studies: Path, speech_cache: SpeechCache, cli: Cli
) -> None:
    db, csv = tmp_path / "study.db", tmp_path / "responses.csv"
    simulate = cli(
        "simulate", "--config", studies / "riddles-en.toml", "--participants", "8",
        "--db", db, "--seed", "1", "--cache", speech_cache.folder,
    )  # fmt: skip
    assert simulate.returncode == 0, simulate.stderr
    assert "288 answers" in simulate.stdout
    again = cli(
        "simulate", "--config", studies / "riddles-en.toml", "--participants", "8",
        "--db", db, "--cache", speech_cache.folder,
    )  # fmt: skip
    assert again.returncode == 0
    assert "288 answers" in again.stdout  # everyone had finished: nothing doubled
    export = cli("export", db, "--out", csv)
    assert export.returncode == 0, export.stderr
    lines = csv.read_text(encoding="utf-8").splitlines()
    assert lines[0] == (
        "participant,condition,item,rating,order,position,role,expression,riddle,rt_s,answered_at"
    )
    assert len(lines) == 289
    analyze = cli("analyze", db, "--out", tmp_path / "report", "--json", timeout=300)
    assert analyze.returncode == 0, analyze.stderr
    assert set(json.loads(analyze.stdout)["items"]) >= {"warm", "cold", "boring"}


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--participants", "0"], "--participants must be from 1 to 10000 (0)"),
        (
            ["--participants", "2", "--config", "absent.toml"],
            "absent.toml: no such study configuration",
        ),
    ],
)
def test_simulate_bad_input(
    tmp_path: Path, studies: Path, cli: Cli, arguments: list[str], message: str
) -> None:
    base = ["--config", str(studies / "riddles-fr.toml"), "--db", str(tmp_path / "s.db")]
    result = cli("simulate", *base, *arguments)
    assert result.returncode == 2
    assert result.stderr.strip() == f"laughlab: error: {message}"


def test_export_bad_input(tmp_path: Path, cli: Cli) -> None:
    result = cli("export", tmp_path / "absent.db", "--out", tmp_path / "out.csv")
    assert result.returncode == 2
    assert result.stderr.strip().endswith("absent.db: no such study database")
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"\0" * 4096)
    broken = cli("export", junk, "--out", tmp_path / "out.csv")
    assert broken.returncode == 2
    assert len(broken.stderr.strip().splitlines()) == 1
