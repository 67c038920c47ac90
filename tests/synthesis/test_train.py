"""Training: retraining reproduces the shipped model; `laughlab train` on good and bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from synthesis.bundle import DEFAULT_MODEL, load_bundle, save_model, train_model
from synthesis.corpus import simulate_corpus

LAUGHLAB = Path(sys.executable).parent / "laughlab"


def _train(*arguments: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), "train", *map(str, arguments)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


@pytest.fixture(scope="module")
def small_corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate_corpus(tmp_path_factory.mktemp("train") / "small", episodes=12, subjects=2)


@pytest.mark.slow
def test_retraining_reproduces_the_shipped_model(tmp_path: Path) -> None:
    corpus = simulate_corpus(tmp_path / "default")  # the defaults: seed 2014, 100 episodes
    retrained = save_model(train_model(corpus), tmp_path / "retrained.npz")
    shipped, shipped_meta = load_bundle(DEFAULT_MODEL)
    fresh, fresh_meta = load_bundle(retrained)
    assert fresh_meta == shipped_meta
    assert fresh.keys() == shipped.keys()
    for section, arrays in shipped.items():
        assert fresh[section].keys() == arrays.keys(), section
        for key, value in arrays.items():
            if value.dtype.kind in "US":
                np.testing.assert_array_equal(fresh[section][key], value)
            else:
                np.testing.assert_allclose(
                    fresh[section][key], value, rtol=1e-9, atol=1e-9, err_msg=f"{section}/{key}"
                )


def test_train_command_writes_a_model_and_a_summary(small_corpus: Path, tmp_path: Path) -> None:
    out = tmp_path / "models" / "small.npz"
    result = _train("--corpus", small_corpus, "--out", out)
    assert result.returncode == 0, result.stderr
    assert "12 episodes" in result.stdout
    assert "vowel (0 frames)" in result.stdout  # backed off: no vowel in any corpus we simulate
    assert "silence" in result.stdout
    sections, meta = load_bundle(out)
    assert set(sections) == {"lipjaw", "headbrow", "body", "transcriber"}
    assert "transcriber:" in result.stdout
    assert meta["episodes"] == 12
    assert str(tmp_path) not in out.read_bytes().decode("latin-1")  # no absolute paths inside


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--corpus", "{tmp}/absent", "--out", "{tmp}/m.npz"], "not a corpus folder"),
        (["--corpus", "{corpus}", "--out", "{tmp}/m.json"], "--out must name a .npz file"),
        (["--corpus", "{tmp}", "--out", "{tmp}/m.npz"], "not a corpus folder"),
    ],
    ids=["missing-corpus", "wrong-suffix", "folder-without-manifest"],
)
def test_bad_input_exits_2_with_one_line(
    small_corpus: Path, tmp_path: Path, arguments: list[str], message: str
) -> None:
    filled = [a.format(tmp=tmp_path, corpus=small_corpus) for a in arguments]
    result = _train(*filled)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("laughlab: error: ")
    assert message in lines[0]
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "m.npz").exists()
