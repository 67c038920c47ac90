"""The study's laughter voice: chosen in [agent], female by default, named in one error."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from experiment.config import load_config
from experiment.errors import ExperimentError


def test_the_laugh_voice_is_female_unless_the_study_says(
    study_file: Callable[..., Path],
) -> None:
    assert load_config(study_file()).agent.laugh_voice == "female"
    male = study_file(replace={"smile_s = 2.5": 'smile_s = 2.5\nlaugh_voice = "male"'})
    assert load_config(male).agent.laugh_voice == "male"


def test_an_unknown_laugh_voice_is_named(study_file: Callable[..., Path]) -> None:
    child = study_file(replace={"smile_s = 2.5": 'smile_s = 2.5\nlaugh_voice = "child"'})
    with pytest.raises(ExperimentError, match=r"agent\.laugh_voice.*female, male.*child"):
        load_config(child)
