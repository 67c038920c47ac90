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


def test_benchmark_fits_the_mixed_models_of_a_simulated_study() -> None:
    responses = benchmark.simulated_responses(16, seed=1, riddles=4)
    assert len(responses) == 16 * 4 * 9
    warm = responses[responses["item"] == "warm"]
    # the rotate scheme over the eight alternating orders: each riddle twice per condition
    assert (warm.groupby(["condition", "riddle"]).size() == 4).all()
    benchmark.mixed_analysis(warm)
    assert "riddle" not in benchmark.simulated_responses(8, seed=1).columns


VERSION_KEYS = ("r_version", ".afex", ".emmeans", ".lme4", ".lmerTest", ".ordinal")


def compare(ours: Any, theirs: Any, where: str, *, rel: float = 0.0, abs_: float = 1e-9) -> None:
    if isinstance(ours, dict):
        assert ours.keys() == theirs.keys(), where
        for key in ours:
            compare(ours[key], theirs[key], f"{where}.{key}", rel=rel, abs_=abs_)
    elif isinstance(ours, list):
        assert len(ours) == len(theirs), where
        for index, (a, b) in enumerate(zip(ours, theirs, strict=True)):
            compare(a, b, f"{where}[{index}]", rel=rel, abs_=abs_)
    elif (
        isinstance(ours, float | int)
        and isinstance(theirs, float | int)
        and not (isinstance(ours, bool) or isinstance(theirs, bool))
    ):  # JSON writes 1 for a p that came out 0.999999999999999 in another run
        assert math.isclose(ours, theirs, rel_tol=rel, abs_tol=abs_), where
    elif where.endswith(VERSION_KEYS):
        return
    else:
        assert ours == theirs, where


def r_has(*packages: str) -> bool:
    libraries = "; ".join(f"library({package})" for package in packages)
    check = subprocess.run(["Rscript", "-e", libraries], capture_output=True, check=False)
    return check.returncode == 0


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Rscript") is None, reason="R (Rscript) is not installed")
def test_reference_values_reproduce_in_r(tmp_path: Path) -> None:
    if not r_has("afex", "emmeans", "jsonlite"):
        pytest.skip("R lacks afex, emmeans or jsonlite")
    output = tmp_path / "reference.json"
    subprocess.run(
        ["Rscript", str(FIXTURES / "reference.R"), str(FIXTURES / "study.csv"), str(output)],
        capture_output=True,
        check=True,
    )
    committed = json.loads((FIXTURES / "reference.json").read_text(encoding="utf-8"))
    compare(committed, json.loads(output.read_text(encoding="utf-8")), "reference")


MIXED_STUDIES = {"mixed_fixed.csv": "mixed_fixed.json", "mixed_rotate.csv": "mixed_rotate.json"}
MIXED_STUDIES["study.csv"] = "study_mixed.json"


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Rscript") is None, reason="R (Rscript) is not installed")
@pytest.mark.parametrize("study", list(MIXED_STUDIES))
def test_mixed_reference_values_reproduce_in_r(tmp_path: Path, study: str) -> None:
    if not r_has("lme4", "lmerTest", "ordinal", "afex", "jsonlite"):
        pytest.skip("R lacks lme4, lmerTest, ordinal, afex or jsonlite")
    output = tmp_path / "reference.json"
    subprocess.run(
        ["Rscript", str(FIXTURES / "mixed_reference.R"), str(FIXTURES / study), str(output)],
        capture_output=True,
        check=True,
    )
    committed = json.loads((FIXTURES / MIXED_STUDIES[study]).read_text(encoding="utf-8"))
    # the optimisers of lme4 and ordinal may end a hair apart on another BLAS
    compare(committed, json.loads(output.read_text(encoding="utf-8")), study, rel=1e-6, abs_=1e-8)
