"""Fixtures of the experiment tests: the shipped studies and a speech cache."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from experiment.config import StudyConfig, load_config
from experiment.speech import SpeechCache
from synthesis.resources import ASSETS

STUDIES = ASSETS / "studies"
FRENCH = STUDIES / "riddles-fr.toml"
ENGLISH = STUDIES / "riddles-en.toml"
LAUGHLAB = Path(sys.executable).parent / "laughlab"


def laughlab(*args: object, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run the real console script."""
    command = [str(LAUGHLAB), *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)


@pytest.fixture(scope="session")
def cli() -> Callable[..., subprocess.CompletedProcess[str]]:
    """Runs the real ``laughlab`` console script: ``cli("orders", "--json")``."""
    return laughlab


@pytest.fixture(scope="session")
def laughlab_script() -> Path:
    """The installed ``laughlab`` console script (for processes a test must kill)."""
    return LAUGHLAB


@pytest.fixture(scope="session")
def studies() -> Path:
    """The folder of the shipped studies."""
    return STUDIES


@pytest.fixture(scope="session")
def french() -> StudyConfig:
    return load_config(FRENCH)


@pytest.fixture(scope="session")
def english() -> StudyConfig:
    return load_config(ENGLISH)


@pytest.fixture(scope="session")
def speech_cache(tmp_path_factory: pytest.TempPathFactory) -> SpeechCache:
    return SpeechCache(tmp_path_factory.mktemp("speech"))


@pytest.fixture
def study_file(tmp_path: Path) -> Callable[..., Path]:
    """Write a variant of the French study: ``study_file(replace={old: new}, append=text)``."""

    def write(*, replace: dict[str, str] | None = None, append: str = "") -> Path:
        text = FRENCH.read_text(encoding="utf-8")
        text = text.replace('"../laughs/', f'"{STUDIES.parent}/laughs/')
        for old, new in (replace or {}).items():
            assert old in text, old
            text = text.replace(old, new)
        path = tmp_path / "study.toml"
        path.write_text(text + append, encoding="utf-8")
        return path

    return write
