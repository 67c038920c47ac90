"""``laughlab power``: the JSON document, the text table, the files and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import pytest

from analysis.design import ITEMS, PAIRS
from app.cli import main

LAUGHLAB = Path(sys.executable).with_name("laughlab")
PAPER = Path(__file__).resolve().parents[2] / "assets" / "power" / "paper-2014.toml"
QUICK = ["--participants", "8,16", "--simulations", "200", "--workers", "1"]


def test_json_document_and_files(
    study_csv: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "power"
    status = main(["power", "--pilot", str(study_csv), *QUICK, "--json", "--out", str(out)])
    assert status == 0
    captured = capsys.readouterr()
    document = json.loads(captured.out)
    assert set(document) == {
        "pilot",
        "participants",
        "simulations",
        "posthoc_method",
        "gate",
        "seed",
        "significance",
        "target_power",
        "interval",
        "items",
        "smallest_n_80",
    }
    assert document["participants"] == [8, 16]
    assert document["simulations"] == 200
    assert document["posthoc_method"] == "tukey-mv"
    assert document["gate"] == "anova"
    assert document["interval"] == {"method": "clopper-pearson", "confidence": 0.95}
    assert list(document["items"]) == list(ITEMS)
    warm = document["items"]["warm"]
    assert set(warm) == {"means", "anova", "familywise", "pairs"}
    assert list(warm["pairs"]) == [f"{a}-{b}" for a, b in PAIRS]
    for pair in warm["pairs"].values():
        assert set(pair) == {"direction", "difference", "power", "ci", "opposite"}
        assert len(pair["power"]) == len(pair["ci"]) == 2
        for power, (low, high) in zip(pair["power"], pair["ci"], strict=True):
            assert 0 <= low <= power <= high <= 1
    for per_pair in document["smallest_n_80"].values():
        assert all(n is None or n % 8 == 0 for n in per_pair.values())
    assert "wrote power.png, power.csv" in captured.err
    picture = (out / "power.png").read_bytes()
    assert picture.startswith(b"\x89PNG\r\n\x1a\n")
    assert matplotlib.image.imread(out / "power.png").shape[0] > 200
    rows = (out / "power.csv").read_text(encoding="utf-8").splitlines()
    assert rows[0] == "item,effect,direction,participants,power,ci_low,ci_high"
    assert len(rows) == 1 + len(ITEMS) * (len(PAIRS) + 2) * 2


def test_text_table_and_progress_bar(study_csv: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["power", "--pilot", str(study_csv), *QUICK, "--posthoc", "holm"]) == 0
    captured = capsys.readouterr()
    assert "Warm (warm): means SS" in captured.out
    assert "N=8   N=16  N for 80%" in captured.out
    assert "200 simulated studies per N, stars by holm" in captured.out
    assert "100%" in captured.err  # tqdm's bar


def test_effect_sizes_toml(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["power", "--pilot", str(PAPER), *QUICK, "--json", "--no-progress"])
    assert status == 0
    document = json.loads(capsys.readouterr().out)
    assert document["items"]["warm"]["pairs"]["LL-LS"]["direction"] == "LL"
    assert document["items"]["funny"]["pairs"]["SL-SS"]["direction"] is None


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--participants", "8,x"], "--participants='8,x' must be whole numbers"),
        (["--participants", ""], "must be whole numbers"),
        (["--participants", "8,3"], "N=3 must be >= 4"),
        (["--participants", "8,8"], "repeats a size"),
        (["--simulations", "0"], "--simulations=0 must be >= 1"),
        (["--simulations", "many"], "--simulations='many' must be a whole number"),
        (["--workers", "0"], "--workers=0 must be >= 1"),
        (["--seed", "-1"], "--seed=-1 must be >= 0"),
    ],
)
def test_bad_options_are_one_line_exit_2(
    study_csv: Path, options: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["power", "--pilot", str(study_csv), *options]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("laughlab: error: ")
    assert message in lines[0]


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("missing.csv", None, "missing.csv: no such file"),
        ("missing.toml", None, "missing.toml: no such file"),
        ("bad.toml", "[items.warm\n", "bad.toml: not a readable TOML file"),
        ("bad.toml", "[items.warm]\nmeans = {SS=3, SL=3, LS=3}\n", "has no LL"),
        ("bad.csv", "participant,condition,item,rating\nP1,SS,warm,9\n", "line 2: rating=9"),
    ],
)
def test_bad_pilot_is_one_line_exit_2(
    tmp_path: Path, name: str, text: str | None, message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / name
    if text is not None:
        path.write_text(text, encoding="utf-8")
    assert main(["power", "--pilot", str(path), *QUICK]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1
    assert message in lines[0]


def test_console_script_error_has_no_traceback(tmp_path: Path) -> None:
    result = subprocess.run(
        [str(LAUGHLAB), "power", "--pilot", str(tmp_path / "none.db")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert result.stderr == f"laughlab: error: {tmp_path / 'none.db'}: no such file\n"
