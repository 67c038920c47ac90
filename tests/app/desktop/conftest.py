"""Fixtures of the desktop tests: a quick study and a speech cache.

The display is the private Xvfb of ``tests/app/conftest.py``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from experiment.config import StudyConfig, load_config
from experiment.speech import SpeechCache
from synthesis.resources import ASSETS

FRENCH = ASSETS / "studies" / "riddles-fr.toml"
QUICK = {
    "riddle_pause_s = 1.5": "riddle_pause_s = 0.3",
    "reaction_delay_s = 0.25": "reaction_delay_s = 0.1",
    'listens_laugh = "../laughs/reaction-long.json"': (
        'listens_laugh = "../laughs/reaction-short.json"'
    ),
    "smile_s = 2.5": "smile_s = 1.2",
    "timeout_s = 60.0": "timeout_s = 20.0",
    "rate = 150": "rate = 200",
}
"""The French study with short pauses and reactions and a faster voice: same screens, quicker."""


def quick_study(folder: Path) -> Path:
    """Write the quick French study into ``folder`` (laugh paths made absolute)."""
    text = FRENCH.read_text(encoding="utf-8").replace('"../laughs/', f'"{ASSETS}/laughs/')
    for before, after in QUICK.items():
        old = before.replace('"../laughs/', f'"{ASSETS}/laughs/')
        assert old in text, old
        text = text.replace(old, after.replace('"../laughs/', f'"{ASSETS}/laughs/'))
    path = folder / "quick-fr.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def quick_config(tmp_path_factory: pytest.TempPathFactory) -> StudyConfig:
    return load_config(quick_study(tmp_path_factory.mktemp("study")))


@pytest.fixture(scope="session")
def speech_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("speech")


@pytest.fixture(scope="session")
def speech_cache(speech_folder: Path) -> SpeechCache:
    return SpeechCache(speech_folder)
