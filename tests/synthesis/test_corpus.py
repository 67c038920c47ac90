"""The corpus format, its loader, and the simulated corpus (real files, real Praat)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from synthesis import PAPER_COUNTS, SynthesisError
from synthesis.corpus import corpus_info, open_corpus, read_label_map, simulate_corpus
from synthesis.corpus.truth import frame_classes, truth_context
from synthesis.faps import MOTION_CHANNELS
from synthesis.phonemes import PHONEMES
from synthesis.resources import ASSETS

LAUGHLAB = str(Path(sys.executable).parent / "laughlab")


@pytest.fixture(scope="module")
def default_corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The default simulated corpus (100 episodes, 4 subjects), built once for this module."""
    return simulate_corpus(tmp_path_factory.mktemp("corpus") / "default")


@pytest.fixture
def small_corpus(tmp_path: Path) -> Path:
    return simulate_corpus(tmp_path / "small", seed=7, episodes=6, subjects=2)


def _files(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def test_same_seed_gives_identical_files(tmp_path: Path) -> None:
    first = simulate_corpus(tmp_path / "a", seed=11, episodes=5, subjects=2)
    second = simulate_corpus(tmp_path / "b", seed=11, episodes=5, subjects=2)
    other = simulate_corpus(tmp_path / "c", seed=12, episodes=5, subjects=2)
    assert _files(first) == _files(second)
    assert _files(first).keys() == _files(other).keys()
    assert _files(first) != _files(other)


def test_default_corpus_matches_the_papers_shares(default_corpus: Path) -> None:
    info = corpus_info(default_corpus)
    assert info["episodes"] == 100
    assert info["subjects"] == 4
    total = sum(info["phonemes"].values())
    assert 1800 <= total <= 2200
    paper_total = sum(PAPER_COUNTS.values())
    for label, count in PAPER_COUNTS.items():
        share = info["phonemes"][label] / total
        if count >= 20:
            assert share == pytest.approx(count / paper_total, rel=0.25), label
    assert info["phonemes"]["vowel"] == 0
    assert 1 <= info["phonemes"]["glotstop"] <= 20
    assert 100 < info["seconds"] < 600


def test_loader_streams_episodes_with_praat_prosody(small_corpus: Path) -> None:
    corpus = open_corpus(small_corpus)
    assert corpus.channels == MOTION_CHANNELS
    episodes = list(corpus.episodes())
    assert [e.id for e in episodes] == [e.id for e in corpus.entries]
    for episode in episodes:
        prosody = episode.request.prosody
        assert prosody is not None
        assert prosody.n_frames == round(episode.request.duration * 100)
        assert prosody.voiced.any()
        assert abs(episode.motion.n_frames - episode.request.duration * 25) <= 1
        assert episode.motion.names == MOTION_CHANNELS
        assert np.isfinite(episode.motion.values).all()
    only = list(corpus.episodes(subjects={"S02"}))
    assert only
    assert {e.subject for e in only} == {"S02"}


def test_motion_follows_the_hidden_model(default_corpus: Path) -> None:
    """Least squares on the corpus predicts the lip/jaw targets closely for well-sampled classes."""
    corpus = open_corpus(default_corpus)
    truth = np.load(default_corpus / "truth.npz", allow_pickle=False)
    frames: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
    for episode in corpus.episodes():
        times = np.arange(episode.motion.n_frames) / episode.motion.fps
        assert episode.request.prosody is not None
        theta = truth_context(episode.request.prosody, times)
        classes = frame_classes(episode.request, times)
        lips = episode.motion.values[:, :22]
        # Articulators pass from one class's target to the next over ~0.1 s: compare the
        # frames that are at least 60 ms from a boundary.
        inner = np.asarray(episode.request.boundaries[1:-1])
        distance = np.min(np.abs(times[:, None] - inner[None, :]), axis=1, initial=np.inf)
        for c in np.unique(classes):
            mask = (classes == c) & (distance >= 0.06)
            frames.setdefault(int(c), []).append((theta[mask], lips[mask]))
    checked = 0
    for c, parts in frames.items():
        theta = np.vstack([p[0] for p in parts])
        lips = np.vstack([p[1] for p in parts])
        if len(lips) < 100:
            continue
        omega = np.column_stack([theta, np.ones(len(theta))])
        fitted = np.linalg.lstsq(omega, lips, rcond=None)[0]
        true_mean = theta @ truth["lip_W"][c].T + truth["lip_mu"][c]
        error = np.sqrt(np.mean((omega @ fitted - true_mean) ** 2))
        spread = np.sqrt(np.mean((true_mean - true_mean.mean(0)) ** 2)) + 1.0
        assert error < max(0.25 * spread, 15.0), PHONEMES[c]
        checked += 1
    assert checked >= 4


def test_head_tilts_back_more_in_strong_laughs(default_corpus: Path) -> None:
    corpus = open_corpus(default_corpus)
    strong, weak = [], []
    for episode in corpus.episodes():
        mean_pitch = float(episode.motion.column("head_pitch").mean())
        (strong if episode.request.intensity > 0.75 else weak).append(mean_pitch)
    assert np.mean(strong) < np.mean(weak) - 0.01


def test_simulate_refuses_a_folder_with_files(tmp_path: Path) -> None:
    (tmp_path / "x.txt").write_text("keep me")
    with pytest.raises(SynthesisError, match="not empty"):
        simulate_corpus(tmp_path, episodes=2)
    assert (tmp_path / "x.txt").read_text() == "keep me"


@pytest.mark.parametrize(
    ("manifest", "message"),
    [
        ("not json", "unreadable manifest"),
        ('{"format": "other"}', "not a laughlab-corpus manifest"),
        ('{"format": "laughlab-corpus", "version": 9}', "unsupported version"),
        ('{"format": "laughlab-corpus", "version": 1, "fps": -3}', "fps=-3 must be in 1..1000"),
    ],
)
def test_bad_manifest_is_a_clear_error(tmp_path: Path, manifest: str, message: str) -> None:
    (tmp_path / "manifest.json").write_text(manifest)
    with pytest.raises(SynthesisError, match=message):
        open_corpus(tmp_path)


def test_episode_with_unknown_subject_is_refused(small_corpus: Path) -> None:
    path = small_corpus / "manifest.json"
    data = json.loads(path.read_text())
    data["episodes"][0]["subject"] = "S99"
    path.write_text(json.dumps(data))
    with pytest.raises(SynthesisError, match=r"unknown subject.*S99"):
        open_corpus(small_corpus)


def test_label_map_turns_source_labels_into_classes(small_corpus: Path) -> None:
    corpus = open_corpus(small_corpus)
    original = next(corpus.episodes())
    textgrid = small_corpus / corpus.entries[0].segmentation
    # Relabel as an AVLaughterCycle annotator would (IPA), then map back with the shipped table.
    ipa = {'"a"': '"ɑ"', '"fricative"': '"h"', '"silence"': '"sil"', '"nasal"': '"m"'}
    text = textgrid.read_text(encoding="utf-8")
    for ours, theirs in ipa.items():
        text = text.replace(ours, theirs)
    textgrid.write_text(text, encoding="utf-8")
    shutil.copy(ASSETS / "corpus" / "avlaughtercycle-labels.tsv", small_corpus / "labels.tsv")
    data = json.loads((small_corpus / "manifest.json").read_text())
    data["label_map"] = "labels.tsv"
    (small_corpus / "manifest.json").write_text(json.dumps(data))
    assert '"ɑ"' in textgrid.read_text(encoding="utf-8")
    relabelled = next(open_corpus(small_corpus).episodes())
    assert relabelled.request.labels == original.request.labels


def test_label_map_errors_name_the_line(tmp_path: Path) -> None:
    path = tmp_path / "labels.tsv"
    path.write_text("# comment\nh\tfricative\nzz\tnot-a-class\n", encoding="utf-8")
    with pytest.raises(SynthesisError, match=r"line 3.*not-a-class"):
        read_label_map(path)
    path.write_text("h fricative\n", encoding="utf-8")
    with pytest.raises(SynthesisError, match="line 1"):
        read_label_map(path)


def test_truncated_motion_file_is_a_clear_error(small_corpus: Path) -> None:
    corpus = open_corpus(small_corpus)
    motion = small_corpus / corpus.entries[0].motion
    lines = motion.read_text().splitlines()
    motion.write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    with pytest.raises(SynthesisError, match=r"motion has \d+ frames"):
        next(corpus.episodes())


def test_cli_simulate_and_info(tmp_path: Path) -> None:
    out = tmp_path / "c"
    done = subprocess.run(
        [LAUGHLAB, "corpus", "simulate", "--out", str(out), "--episodes", "3", "--subjects", "1"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    info = subprocess.run(
        [LAUGHLAB, "corpus", "info", str(out), "--json"], capture_output=True, text=True, check=True
    )
    data = json.loads(info.stdout)
    assert set(data) == {"episodes", "subjects", "seconds", "phonemes"}
    assert data["episodes"] == 3
    assert list(data["phonemes"]) == list(PHONEMES)


@pytest.mark.parametrize(
    "args",
    [
        ["corpus", "info", "no-such-folder"],
        ["corpus", "simulate", "--out", "x", "--episodes", "0"],
    ],
)
def test_cli_bad_corpus_input_is_one_line(tmp_path: Path, args: list[str]) -> None:
    done = subprocess.run(
        [LAUGHLAB, *args], capture_output=True, text=True, cwd=tmp_path, check=False
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("laughlab: error: ")
    assert "Traceback" not in done.stderr
