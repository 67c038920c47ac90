"""One study design: analysis's copy (it imports nothing of the project) equals experiment's
and the study database's SQL."""

from __future__ import annotations

import re
import sqlite3
from pathlib import Path

import pytest

import analysis.design
import experiment.design
from experiment.storage import StudyDatabase


def _schema(path: Path) -> str:
    with StudyDatabase(path, study="design") as db:
        rows = db.connection.execute("SELECT sql FROM sqlite_master WHERE sql IS NOT NULL")
        return "\n".join(row[0] for row in rows)


def _listed(schema: str, column: str) -> tuple[str, ...]:
    """The values of ``column IN ('A', 'B', ...)`` in a CHECK constraint."""
    found = re.search(rf"CHECK \({column} IN \(([^)]*)\)\)", schema)
    assert found is not None, f"no CHECK ({column} IN ...) in the schema"
    return tuple(re.findall(r"'([^']*)'", found.group(1)))


def test_analysis_has_experiment_conditions_items_and_ratings() -> None:
    assert analysis.design.CONDITIONS == experiment.design.CONDITIONS
    assert analysis.design.ITEMS == experiment.design.ITEMS
    assert (analysis.design.RATING_MIN, analysis.design.RATING_MAX) == (
        experiment.design.RATING_MIN,
        experiment.design.RATING_MAX,
    )


@pytest.mark.parametrize("condition", experiment.design.CONDITIONS)
def test_factors_of_each_condition_agree(condition: str) -> None:
    assert analysis.design.ROLE[condition] == experiment.design.role_of(condition)
    assert analysis.design.EXPRESSION[condition] == experiment.design.expression_of(condition)


def test_the_database_checks_the_same_conditions_and_ratings(tmp_path: Path) -> None:
    schema = _schema(tmp_path / "study.db")
    assert _listed(schema, "condition") == experiment.design.CONDITIONS
    bounds = re.search(r"CHECK \(rating BETWEEN (\d+) AND (\d+)\)", schema)
    assert bounds is not None
    assert (int(bounds[1]), int(bounds[2])) == (
        experiment.design.RATING_MIN,
        experiment.design.RATING_MAX,
    )


def test_the_database_refuses_a_condition_outside_the_design(tmp_path: Path) -> None:
    path = tmp_path / "study.db"
    with StudyDatabase(path, study="design") as db:
        db.connection.execute(
            "INSERT INTO participants VALUES ('P01', 1, 1, '2026-01-01T00:00:00', NULL)"
        )
        for position, condition in enumerate(experiment.design.CONDITIONS, start=1):
            db.connection.execute(
                "INSERT INTO trials VALUES ('P01', ?, ?, 'r', NULL)", (position, condition)
            )
        with pytest.raises(sqlite3.IntegrityError, match="CHECK"):
            db.connection.execute("INSERT INTO trials VALUES ('P01', 5, 'XX', 'r', NULL)")


def test_the_responses_view_derives_role_and_expression_as_the_design(tmp_path: Path) -> None:
    """The view's CASE on the condition's letters gives what ``role_of``/``expression_of`` give."""
    path = tmp_path / "study.db"
    with StudyDatabase(path, study="design") as db:
        connection = db.connection
        connection.execute(
            "INSERT INTO participants VALUES ('P01', 1, 1, '2026-01-01T00:00:00', NULL)"
        )
        for position, condition in enumerate(experiment.design.CONDITIONS, start=1):
            connection.execute(
                "INSERT INTO trials VALUES ('P01', ?, ?, 'r', NULL)", (position, condition)
            )
            connection.execute(
                "INSERT INTO answers VALUES ('P01', ?, 'funny', 0, 3, 1.0, 't', 1)", (position,)
            )
        rows = connection.execute("SELECT condition, role, expression FROM responses").fetchall()
    assert rows == [
        (c, experiment.design.role_of(c), experiment.design.expression_of(c))
        for c in experiment.design.CONDITIONS
    ]
