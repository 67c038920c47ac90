"""Leave-one-subject-out evaluation of head/eyebrow selection on a small simulated corpus."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from synthesis import SynthesisError
from synthesis.corpus import simulate_corpus
from synthesis.evaluation.headbrow import evaluate_headbrow


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate_corpus(tmp_path_factory.mktemp("evaluate") / "corpus", seed=3, episodes=12)


def test_scores_have_the_contract_shape_and_rank_the_methods(corpus: Path) -> None:
    result = evaluate_headbrow(corpus)
    assert list(result) == ["head_brow"]
    scores = result["head_brow"]
    assert set(scores) == {"viterbi", "greedy", "random"}
    for method in scores.values():
        assert set(method) == {"cost", "join_jump", "duration_error"}
        assert all(math.isfinite(v) and v >= 0 for v in method.values())
    assert scores["viterbi"]["cost"] <= scores["greedy"]["cost"] < scores["random"]["cost"]
    assert scores["viterbi"]["join_jump"] < scores["random"]["join_jump"]
    assert scores["viterbi"]["duration_error"] < scores["random"]["duration_error"]
    assert json.loads(json.dumps(result)) == result
    assert evaluate_headbrow(corpus) == result


def test_gamma_trades_join_jumps_for_duration_error(corpus: Path) -> None:
    durations = evaluate_headbrow(corpus, gamma=1.0)["head_brow"]["viterbi"]
    joins = evaluate_headbrow(corpus, gamma=0.3)["head_brow"]["viterbi"]
    assert durations["duration_error"] < joins["duration_error"]
    assert joins["join_jump"] < durations["join_jump"]


def test_one_subject_is_not_enough(tmp_path: Path) -> None:
    single = simulate_corpus(tmp_path / "one", seed=2, episodes=3, subjects=1)
    with pytest.raises(SynthesisError, match=r"at least 2 subjects \(got 1\)"):
        evaluate_headbrow(single)
