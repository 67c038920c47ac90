"""Package boundaries, the benchmark entry point and, where R is installed, R's values afresh."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import analysis
from app.benchmarks import analysis as benchmark

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "analysis"


def test_depends_on_no_other_package_and_imports_errors_cheaply() -> None:
    code = (
        "import sys, analysis.errors\n"
        "assert 'pandas' not in sys.modules, 'analysis.errors pulled in pandas'\n"
        "import analysis, analysis.report, analysis.study\n"
        "analysis.analyze\n"
        "bad = [m for m in ('synthesis', 'experiment', 'app') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_public_api_is_listed() -> None:
    for name in analysis.__all__:
        assert getattr(analysis, name) is not None
        assert name in (analysis.__doc__ or "")
    with pytest.raises(AttributeError):
        _ = analysis.not_a_name  # type: ignore[attr-defined]


def test_benchmark_analyses_a_simulated_study() -> None:
    responses = benchmark.simulated_responses(40, seed=1)
    assert len(responses) == 40 * 4 * 9
    assert responses["rating"].between(1, 5).all()
    benchmark.full_analysis(responses[responses["item"].isin(["warm", "cold"])])


def compare(ours: Any, theirs: Any, where: str) -> None:
    if isinstance(ours, dict):
        assert ours.keys() == theirs.keys(), where
        for key in ours:
            compare(ours[key], theirs[key], f"{where}.{key}")
    elif isinstance(ours, list):
        assert len(ours) == len(theirs), where
        for index, (a, b) in enumerate(zip(ours, theirs, strict=True)):
            compare(a, b, f"{where}[{index}]")
    elif isinstance(ours, float) and isinstance(theirs, float | int):
        assert math.isclose(ours, theirs, abs_tol=1e-9), where
    elif where.endswith(("r_version", ".afex", ".emmeans")):
        return
    else:
        assert ours == theirs, where


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Rscript") is None, reason="R (Rscript) is not installed")
def test_reference_values_reproduce_in_r(tmp_path: Path) -> None:
    check = subprocess.run(
        ["Rscript", "-e", "library(afex); library(emmeans); library(jsonlite)"],
        capture_output=True,
        check=False,
    )
    if check.returncode != 0:
        pytest.skip("R lacks afex, emmeans or jsonlite")
    output = tmp_path / "reference.json"
    subprocess.run(
        ["Rscript", str(FIXTURES / "reference.R"), str(FIXTURES / "study.csv"), str(output)],
        capture_output=True,
        check=True,
    )
    committed = json.loads((FIXTURES / "reference.json").read_text(encoding="utf-8"))
    compare(committed, json.loads(output.read_text(encoding="utf-8")), "reference")
