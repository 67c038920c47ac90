"""Reading and validating responses: the tidy CSV, the study database and every error."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import AnalysisError, read_responses, validate_responses
from analysis.design import OPTIONAL_COLUMNS, REQUIRED_COLUMNS


def write(tmp_path: Path, text: str, name: str = "responses.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_fixture_study_reads_with_every_column(responses: pd.DataFrame) -> None:
    assert list(responses.columns) == [*REQUIRED_COLUMNS, *OPTIONAL_COLUMNS]
    assert responses["participant"].nunique() == 24
    assert set(responses["condition"]) == {"SS", "SL", "LS", "LL"}
    assert responses["rating"].dtype == float
    assert responses["rating"].isna().sum() == 1  # the one blank answer


def test_analysis_error_is_a_value_error() -> None:
    assert issubclass(AnalysisError, ValueError)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("P3,LS,warm,2", "P3,XX,warm,2", "line 12: condition='XX' is not one of SS, SL, LS, LL"),
        ("P3,LS,warm,2", "P3,LS,warm,7", "line 12: rating=7 is not an integer from 1 to 5"),
        ("P3,LS,warm,2", "P3,LS,warm,0", "line 12: rating=0 is not an integer from 1 to 5"),
        ("P3,LS,warm,2", "P3,LS,warm,2.5", "line 12: rating=2.5 is not an integer from 1 to 5"),
        ("P3,LS,warm,2", "P3,LS,warm,good", "line 12: rating='good' is not a number"),
        ("P3,LS,warm,2", "P3,LS,hot,2", "line 12: item='hot' is not one of funny"),
        ("P3,LS,warm,2", ",LS,warm,2", "line 12: empty participant id"),
        ("P3,LS,warm,2", "P3,SS,warm,2", "line 10: duplicated answer participant='P3' "),
    ],
)
def test_bad_rows_are_named(
    tmp_path: Path, tidy_text: str, old: str, new: str, message: str
) -> None:
    path = write(tmp_path, tidy_text.replace(old, new))
    with pytest.raises(AnalysisError, match="responses.csv " + message.replace("(", r"\(")) as info:
        read_responses(path)
    assert str(path) in str(info.value)


def test_duplicate_names_both_lines(tmp_path: Path, tidy_text: str) -> None:
    path = write(tmp_path, tidy_text + "P2,LL,warm,3\n")
    with pytest.raises(AnalysisError, match=r"line 9: duplicated .* \(again at line 18\)"):
        read_responses(path)


def test_missing_column_is_named(tmp_path: Path, tidy_text: str) -> None:
    text = "\n".join(",".join(line.split(",")[:3]) for line in tidy_text.splitlines())
    with pytest.raises(AnalysisError, match=r"missing column\(s\) rating \(has: participant"):
        read_responses(write(tmp_path, text))


@pytest.mark.parametrize(
    ("text", "message"),
    [("", "the file is empty"), ("participant,condition,item,rating\n", "no responses")],
)
def test_empty_inputs(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(AnalysisError, match=message):
        read_responses(write(tmp_path, text))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(AnalysisError, match="no such file"):
        read_responses(tmp_path / "absent.csv")


def test_blank_rating_is_a_missing_answer(tmp_path: Path, tidy_text: str) -> None:
    responses = read_responses(write(tmp_path, tidy_text.replace("P3,LS,warm,2", "P3,LS,warm,")))
    assert np.isnan(responses["rating"].iloc[10])
    assert responses["rating"].notna().sum() == 15


def test_in_memory_frame_with_numbers(rng: np.random.Generator) -> None:
    frame = pd.DataFrame(
        {
            "participant": np.repeat([1, 2, 3], 4),
            "condition": ["SS", "SL", "LS", "LL"] * 3,
            "item": "cold",
            "rating": rng.integers(1, 6, 12),
        }
    )
    clean = validate_responses(frame)
    assert clean["participant"].tolist()[:4] == ["1"] * 4
    assert clean["rating"].tolist() == frame["rating"].astype(float).tolist()


def make_database(path: Path, frame: pd.DataFrame) -> None:
    """A study database whose answers table differs from the tidy shape, plus the view."""
    with sqlite3.connect(path) as connection:
        connection.execute(
            "CREATE TABLE answers (id INTEGER PRIMARY KEY, participant_id TEXT, condition TEXT, "
            "item TEXT, value INTEGER, position INTEGER)"
        )
        connection.executemany(
            "INSERT INTO answers (participant_id, condition, item, value, position) "
            "VALUES (?, ?, ?, ?, ?)",
            [
                (
                    r.participant,
                    r.condition,
                    r.item,
                    None if np.isnan(r.rating) else int(r.rating),
                    int(r.position),
                )
                for r in frame.itertuples()
            ],
        )
        connection.execute(
            "CREATE VIEW responses AS SELECT participant_id AS participant, condition, item, "
            "value AS rating, position FROM answers ORDER BY id"
        )
    connection.close()


def test_study_database_reads_like_the_csv(tmp_path: Path, responses: pd.DataFrame) -> None:
    path = tmp_path / "study.db"
    make_database(path, responses)
    from_db = read_responses(path)
    assert list(from_db.columns) == [*REQUIRED_COLUMNS, "position"]
    pd.testing.assert_frame_equal(
        from_db[list(REQUIRED_COLUMNS)], responses[list(REQUIRED_COLUMNS)]
    )


def test_database_errors_name_the_row(tmp_path: Path, responses: pd.DataFrame) -> None:
    path = tmp_path / "study.db"
    make_database(path, responses)
    with sqlite3.connect(path) as connection:
        connection.execute("UPDATE answers SET value = 9 WHERE id = 5")
    connection.close()
    with pytest.raises(AnalysisError, match=r"study.db \(table responses\) row 5: rating=9"):
        read_responses(path)


def test_database_without_responses(tmp_path: Path) -> None:
    path = tmp_path / "other.db"
    with sqlite3.connect(path) as connection:
        connection.execute("CREATE TABLE sessions (id INTEGER)")
    connection.close()
    with pytest.raises(
        AnalysisError, match=r"no table or view named 'responses' \(tables: sessions"
    ):
        read_responses(path)
