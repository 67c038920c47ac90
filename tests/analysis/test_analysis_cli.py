"""``laughlab analyze``: the files, the JSON document and one-line errors on bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from app.cli import main

LAUGHLAB = Path(sys.executable).with_name("laughlab")


@pytest.fixture(scope="module")
def small_csv(study_csv: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two items of the fixture study (one with an exclusion): quick to analyse."""
    lines = study_csv.read_text(encoding="utf-8").splitlines()
    kept = [lines[0]] + [line for line in lines[1:] if line.split(",")[2] in ("funny", "cold")]
    path = tmp_path_factory.mktemp("small") / "small.csv"
    path.write_text("\n".join(kept) + "\n", encoding="utf-8")
    return path


def test_writes_report_and_prints_table1(
    small_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["analyze", str(small_csv), "--out", str(tmp_path / "out")])
    assert status == 0
    shown = capsys.readouterr().out
    assert shown.startswith("| Conditions | Cold |\n|---|---|\n| SL-SS | n.s. |\n| LL-LS | LS*** |")
    assert "stars: tukey-mv; 1 participant-item exclusion(s)" in shown
    assert (tmp_path / "out" / "report.html").is_file()
    assert (tmp_path / "out" / "table1.tex").is_file()


def test_json_output(small_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    status = main(
        ["analyze", str(small_csv), "--out", str(tmp_path), "--posthoc", "holm", "--json"]
    )
    assert status == 0
    document = json.loads(capsys.readouterr().out)
    assert document["posthoc_method"] == "holm"
    assert set(document) == {"posthoc_method", "items", "table1"}
    assert document["items"]["cold"]["n"] == 23
    assert document["table1"]["rows"][0]["pair"] == "SL-SS"


def test_gate_anova_keeps_stars_only_where_the_anova_is_significant(
    study_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # In the fixture study "spontaneous" has one tukey-mv pair at p < .05 although its
    # RM-ANOVA is not significant (Greenhouse-Geisser p = .22): gated, its column is all n.s.
    documents = {}
    for gate in ("none", "anova"):
        args = ["analyze", str(study_csv), "--out", str(tmp_path / gate), "--json"]
        args += ["--columns", "spontaneous,warm,cold", "--gate", gate]
        assert main(args) == 0
        documents[gate] = json.loads(capsys.readouterr().out)
    assert "posthoc_gate" not in documents["none"]
    assert documents["anova"]["posthoc_gate"] == "anova"
    items = documents["none"]["items"]
    assert items["spontaneous"]["anova"]["p_gg"] > 0.05
    assert any(row["p_adj"] < 0.05 for row in items["spontaneous"]["posthoc"])
    assert items["warm"]["anova"]["p_gg"] < 0.05
    assert items["cold"]["anova"]["p_gg"] < 0.05
    ungated, gated = (documents[g]["table1"]["rows"] for g in ("none", "anova"))
    assert any(row["cells"]["spontaneous"] != "n.s." for row in ungated)
    for before, after in zip(ungated, gated, strict=True):
        assert after["cells"]["spontaneous"] == "n.s."
        assert after["cells"]["warm"] == before["cells"]["warm"]
        assert after["cells"]["cold"] == before["cells"]["cold"]
    assert documents["anova"]["items"] == items  # the p-values themselves are not gated
    report = (tmp_path / "anova" / "report.html").read_text(encoding="utf-8")
    assert "only in items whose repeated-measures ANOVA is significant" in report


def test_columns_option(
    small_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    main(["analyze", str(small_csv), "--out", str(tmp_path), "--json", "--columns", "funny,cold"])
    assert json.loads(capsys.readouterr().out)["table1"]["columns"] == ["funny", "cold"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("participant,condition,item\nP1,SS,warm\n", "missing column(s) rating"),
        ("participant,condition,item,rating\nP1,SX,warm,3\n", "line 2: condition='SX'"),
        ("participant,condition,item,rating\nP1,SS,warm,6\n", "line 2: rating=6"),
        (
            "participant,condition,item,rating\nP1,SS,warm,3\nP1,SS,warm,4\n",
            "line 2: duplicated answer",
        ),
    ],
)
def test_bad_input_is_one_line_exit_2(
    tmp_path: Path, text: str, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    data = tmp_path / "bad.csv"
    data.write_text(text, encoding="utf-8")
    assert main(["analyze", str(data), "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"laughlab: error: {data}")
    assert message in lines[0]


def test_console_script_error_has_no_traceback(tmp_path: Path) -> None:
    data = tmp_path / "bad.csv"
    data.write_text("participant,condition,item,rating\nP1,SS,warm,9\n", encoding="utf-8")
    result = subprocess.run(
        [str(LAUGHLAB), "analyze", str(data), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert result.stderr == (
        f"laughlab: error: {data} line 2: rating=9 is not an integer from 1 to 5\n"
    )


def test_unknown_column_option(
    small_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["analyze", str(small_csv), "--out", str(tmp_path), "--columns", "hot"])
    assert status == 2
    assert "laughlab: error: Table 1 column(s) 'hot' not in the data" in capsys.readouterr().err


def test_mixed_json_has_the_contract_shape(
    small_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["analyze", str(small_csv), "--out", str(tmp_path), "--mixed", "--json"])
    assert status == 0
    document = json.loads(capsys.readouterr().out)
    assert set(document) == {"posthoc_method", "items", "table1", "mixed"}
    assert list(document["mixed"]) == ["funny", "cold"]
    terms = ["conditionSL", "conditionLS", "conditionLL"]
    for entry in document["mixed"].values():
        assert set(entry) == {"lmm", "clmm"}
        lmm, clmm = entry["lmm"], entry["clmm"]
        assert set(lmm) == {"fixed", "variances", "reml_loglik", "singular"}
        assert list(lmm["fixed"]) == ["(Intercept)", *terms]
        for values in lmm["fixed"].values():
            assert set(values) == {"estimate", "se", "df", "t", "p"}
        assert set(lmm["variances"]) == {"participant", "riddle", "residual"}
        assert set(clmm) == {"thresholds", "fixed", "variances", "loglik", "singular"}
        assert list(clmm["thresholds"]) == ["1|2", "2|3", "3|4", "4|5"]
        assert list(clmm["fixed"]) == terms
        for values in clmm["fixed"].values():
            assert set(values) == {"estimate", "se", "z", "p"}
        assert set(clmm["variances"]) == {"participant", "riddle"}
        assert isinstance(lmm["singular"], bool)
        assert isinstance(clmm["singular"], bool)
    assert (tmp_path / "mixed.csv").is_file()
    assert (tmp_path / "mixed_contrasts.csv").is_file()


def test_mixed_without_riddle_column_is_one_line_exit_2(
    tmp_path: Path, tidy_text: str, capsys: pytest.CaptureFixture[str]
) -> None:
    data = tmp_path / "no_riddles.csv"
    data.write_text(tidy_text, encoding="utf-8")
    assert main(["analyze", str(data), "--out", str(tmp_path / "out"), "--mixed"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"laughlab: error: {data}: the mixed models need a 'riddle' column")
    assert not (tmp_path / "out").exists()
