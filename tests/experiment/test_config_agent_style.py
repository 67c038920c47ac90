"""The study's agent: ``[agent] style`` female or male, the laughter voice following it unless
the study sets both, a bad value named in one line."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from experiment.config import load_config
from experiment.errors import ExperimentError

LAUGHLAB = Path(sys.executable).parent / "laughlab"


def _agent(study_file: Callable[..., Path], lines: str) -> tuple[str, str]:
    agent = load_config(study_file(replace={"smile_s = 2.5": f"smile_s = 2.5\n{lines}"})).agent
    return agent.style, agent.laugh_voice


def test_the_agent_is_female_unless_the_study_says(study_file: Callable[..., Path]) -> None:
    agent = load_config(study_file()).agent
    assert (agent.style, agent.laugh_voice) == ("female", "female")


@pytest.mark.parametrize(
    ("lines", "expected"),
    [
        ('style = "male"', ("male", "male")),
        ('laugh_voice = "male"', ("male", "male")),
        ('style = "female"', ("female", "female")),
        # set both, a study may pair a look with the other voice
        ('style = "male"\nlaugh_voice = "female"', ("male", "female")),
        ('style = "female"\nlaugh_voice = "male"', ("female", "male")),
    ],
)
def test_a_missing_key_follows_the_other(
    study_file: Callable[..., Path], lines: str, expected: tuple[str, str]
) -> None:
    assert _agent(study_file, lines) == expected


@pytest.mark.parametrize("value", ['"robot"', '""', "3"])
def test_a_bad_style_is_named(study_file: Callable[..., Path], value: str) -> None:
    bad = study_file(replace={"smile_s = 2.5": f"smile_s = 2.5\nstyle = {value}"})
    with pytest.raises(ExperimentError, match=r"study\.toml: agent\.style "):
        load_config(bad)


def test_a_bad_style_exits_2_in_one_line(study_file: Callable[..., Path], tmp_path: Path) -> None:
    bad = study_file(replace={"smile_s = 2.5": 'smile_s = 2.5\nstyle = "robot"'})
    result = subprocess.run(
        [LAUGHLAB, "simulate", "--config", bad, "--participants", "1", "--db", tmp_path / "s.db"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("laughlab: error: ")
    assert str(bad) in lines[0]
    assert "agent.style must be one of female, male ('robot')" in lines[0]
    assert not (tmp_path / "s.db").exists()
