"""Lip/jaw evaluation: held-out scores against baselines, recovery of the simulated truth."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from synthesis import SynthesisError
from synthesis.corpus import simulate_corpus
from synthesis.evaluation import evaluate_lipjaw

LAUGHLAB = Path(sys.executable).parent / "laughlab"
BASELINES = ("phoneme_mean", "global_linear", "intensity_threshold")


@pytest.fixture(scope="module")
def default_corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The default simulated corpus (100 episodes, 4 subjects), built once for this module."""
    return simulate_corpus(tmp_path_factory.mktemp("evaluate") / "default")


@pytest.fixture(scope="module")
def result(default_corpus: Path) -> dict[str, Any]:
    return evaluate_lipjaw(default_corpus)


def test_result_has_the_documented_shape(result: dict[str, Any]) -> None:
    scores = dict(result["lip_jaw"])
    assert {"cgm", "cgm_articulatory", "cgm_mlpg", *BASELINES} <= scores.keys()
    truth = scores.pop("truth")
    assert set(truth) == {"jump", "jerk"}
    for name, score in scores.items():
        assert set(score) == {"rmse", "r", "jump", "jerk"}, name
        assert score["jump"] > 0
        assert score["jerk"] > 0
        assert math.isfinite(score["rmse"])
        assert score["rmse"] > 0
        assert -1 <= score["r"] <= 1
    json.dumps(result, allow_nan=False)


def test_cgm_beats_every_baseline(result: dict[str, Any]) -> None:
    scores = result["lip_jaw"]
    for baseline in BASELINES:
        assert scores["cgm"]["rmse"] < scores[baseline]["rmse"], baseline
        assert scores["cgm"]["r"] > scores[baseline]["r"], baseline


def test_the_default_smoother_wins_held_out_and_moves_like_the_recordings(
    result: dict[str, Any],
) -> None:
    # The simulated articulators are continuous (critically damped toward the class targets):
    # following the class means through the same kind of dynamics predicts held-out motion
    # better than switching classes at the boundary, cross-fading or MLPG, and its jump at
    # boundaries and its jerk are within a fifth of the held-out recordings' own.
    scores = result["lip_jaw"]
    chosen = scores["cgm_articulatory"]
    for other in ("cgm", "cgm_unsmoothed", "cgm_mlpg"):
        assert chosen["rmse"] < scores[other]["rmse"], other
    assert chosen["jump"] < scores["cgm_unsmoothed"]["jump"]
    for measure in ("jump", "jerk"):
        assert abs(chosen[measure] / scores["truth"][measure] - 1) < 0.2, measure


def test_cgm_recovers_the_simulated_truth(result: dict[str, Any]) -> None:
    recovery = result["lip_jaw_recovery"]
    assert recovery["relative"] < 0.2  # mean error under a fifth of the spread of the means
    for label, item in recovery["phonemes"].items():
        if item["frames"] >= 200:
            # FAPU. The CGM has no articulator dynamics of its own: in short open vowels ("a",
            # "e") its class means learn the articulators' undershoot of the target, which its
            # articulatory smoother then applies again (13.6 and 10.4 FAPU for the default corpus).
            assert item["rmse"] < 15.0, label
    assert recovery["phonemes"]["vowel"] == {"frames": 0, "rmse": None}


def test_one_subject_cannot_be_left_out(tmp_path: Path) -> None:
    corpus = simulate_corpus(tmp_path / "one", episodes=3, subjects=1)
    with pytest.raises(SynthesisError, match="at least 2 subjects"):
        evaluate_lipjaw(corpus)


def _evaluate(*arguments: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), "evaluate", *map(str, arguments)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_evaluate_command_prints_json_and_tables(tmp_path: Path) -> None:
    corpus = simulate_corpus(tmp_path / "small", episodes=12, subjects=2)
    result = _evaluate("--corpus", corpus, "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["lip_jaw"]["cgm"]["rmse"] > 0
    assert "lip_jaw_recovery" in data
    table = _evaluate("--corpus", corpus)
    assert table.returncode == 0, table.stderr
    assert "phoneme_mean" in table.stdout
    assert "RMSE" in table.stdout


def test_evaluate_command_on_a_missing_corpus(tmp_path: Path) -> None:
    result = _evaluate("--corpus", tmp_path / "absent")
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"laughlab: error: {tmp_path / 'absent'}: not a corpus folder (no such directory)"
    ]
