"""Fixtures of the analysis tests: the fixture study, its analysis and R's reference values."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from analysis import StudyAnalysis, analyze, read_responses

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "analysis"
STUDY_CSV = FIXTURES / "study.csv"
REFERENCE_JSON = FIXTURES / "reference.json"


@pytest.fixture(scope="session")
def study_csv() -> Path:
    return STUDY_CSV


@pytest.fixture(scope="session")
def responses() -> pd.DataFrame:
    return read_responses(STUDY_CSV)


@pytest.fixture(scope="session")
def study(responses: pd.DataFrame) -> StudyAnalysis:
    return analyze(responses)


@pytest.fixture(scope="session")
def reference() -> dict[str, Any]:
    """R's values per item (tests/fixtures/analysis/reference.R)."""
    return json.loads(REFERENCE_JSON.read_text(encoding="utf-8"))["items"]


@pytest.fixture
def tidy_text() -> str:
    """A small valid tidy CSV: four participants, one item, all conditions."""
    rows = ["participant,condition,item,rating"]
    ratings = {"P1": (3, 4, 2, 5), "P2": (2, 4, 1, 4), "P3": (3, 5, 2, 4), "P4": (4, 4, 3, 5)}
    for participant, values in ratings.items():
        for condition, value in zip(("SS", "SL", "LS", "LL"), values, strict=True):
            rows.append(f"{participant},{condition},warm,{value}")
    return "\n".join(rows) + "\n"
