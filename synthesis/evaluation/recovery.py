"""Parameter recovery of the lip/jaw CGM on a simulated corpus (its ``truth.npz``).

The simulator draws lip/jaw motion from a known CGM whose targets the articulators follow
through critically damped dynamics (:mod:`synthesis.corpus.truth`). Within a class some context
columns are nearly collinear (voicing is always 1 inside a vowel, and the energy level varies
little), so the raw gains W are poorly identified while the predicted motion is not. Recovery
therefore compares, at every frame of the corpus, the fitted model's synthesis (its default
smoother) with the noise-free true motion — the true targets μ(θ_t) through the truth's
articulator dynamics (none for a truth file that does not give them) — the true motion
including the frame-weighted average of the subjects' offsets (which a subject-independent model
absorbs into its offset).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from synthesis.corpus import open_corpus
from synthesis.errors import SynthesisError
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.lipjaw.model import LipJawModel
from synthesis.lipjaw.smoothing import critically_damped
from synthesis.phonemes import PHONEMES

TRUTH_KEYS = ("lip_W", "lip_mu", "subject_offsets")


def truth_path(corpus_dir: str | Path) -> Path | None:
    """The truth file of a simulated corpus, or None for a recorded one."""
    corpus = open_corpus(corpus_dir)
    simulated = corpus.extra.get("simulated")
    if not isinstance(simulated, dict) or not isinstance(simulated.get("truth"), str):
        return None
    path = corpus.root / simulated["truth"]
    return path if path.is_file() else None


def _load_truth(path: Path, n_subjects: int) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as data:
            truth = {key: np.asarray(data[key], dtype=float) for key in TRUTH_KEYS}
            seconds = data.get("articulator_seconds", 0.0)
            truth["articulator_seconds"] = np.asarray(seconds, dtype=float)
    except (OSError, ValueError, KeyError, EOFError) as error:
        raise SynthesisError(f"{path}: unreadable corpus truth ({error})") from None
    k, d = len(PHONEMES), len(LIP_JAW_CHANNELS)
    expected = {"lip_W": (k, d, 3), "lip_mu": (k, d), "subject_offsets": (n_subjects, d)}
    for key, shape in expected.items():
        if truth[key].shape != shape:
            raise SynthesisError(f"{path}: {key} has shape {truth[key].shape}, expected {shape}")
    return truth


def recovery(corpus_dir: str | Path, truth_file: Path) -> dict[str, Any]:
    """How well the shipped CGM, fitted on the whole corpus, recovers the true motion.

    Returns
    -------
    dict
        ``mean_rmse`` (FAPU, over all frames and channels), ``truth_spread`` (standard deviation
        of the true means over frames and channels, FAPU), ``relative`` (their ratio), and
        ``phonemes``: per pseudo-phoneme ``{"frames", "rmse"}`` (``rmse`` None without frames).
    """
    from synthesis.corpus.truth import frame_classes, truth_context

    corpus = open_corpus(corpus_dir)
    truth = _load_truth(truth_file, len(corpus.subjects))
    model = LipJawModel().fit(corpus.episodes())
    subject_index = {s: i for i, s in enumerate(corpus.subject_ids)}
    k, d = len(PHONEMES), len(LIP_JAW_CHANNELS)
    error_sum, error_sq = np.zeros((k, d)), np.zeros(k)
    subject_frames = np.zeros((k, len(corpus.subjects)))
    truth_sum, truth_sq = np.zeros(d), 0.0
    for episode in corpus.episodes():
        times = np.arange(episode.motion.n_frames) / episode.motion.fps
        classes = frame_classes(episode.request, times)
        theta = truth_context(episode.request.prosody, times)  # type: ignore[arg-type]
        target = np.einsum("tdc,tc->td", truth["lip_W"][classes], theta)
        target += truth["lip_mu"][classes]
        seconds = float(truth["articulator_seconds"])
        true_mean = critically_damped(target, episode.motion.fps, seconds)
        fitted = model.predict(episode.request, fps=episode.motion.fps).values
        np.add.at(error_sum, classes, fitted - true_mean)
        np.add.at(error_sq, classes, ((fitted - true_mean) ** 2).sum(axis=1))
        np.add.at(subject_frames[:, subject_index[episode.subject]], classes, 1.0)
        truth_sum += true_mean.sum(axis=0)
        truth_sq += float((true_mean**2).sum())
    return _summary(
        error_sum=error_sum,
        error_sq=error_sq,
        subject_frames=subject_frames,
        truth=truth,
        truth_sum=truth_sum,
        truth_sq=truth_sq,
    )


def _summary(
    *,
    error_sum: np.ndarray,
    error_sq: np.ndarray,
    subject_frames: np.ndarray,
    truth: dict[str, np.ndarray],
    truth_sum: np.ndarray,
    truth_sq: float,
) -> dict[str, Any]:
    d = len(LIP_JAW_CHANNELS)
    frames = subject_frames.sum(axis=1)
    share = subject_frames / np.maximum(frames, 1.0)[:, None]
    offset = share @ truth["subject_offsets"]  # (K, d): what each class's offset absorbs
    # Σ (e - o)² = Σ e² - 2 o·Σ e + n |o|², per class.
    squared = error_sq - 2 * (offset * error_sum).sum(axis=1) + frames * (offset**2).sum(axis=1)
    squared = np.maximum(squared, 0.0)
    n_values = frames.sum() * d
    mean_rmse = float(np.sqrt(squared.sum() / n_values))
    mean_value = truth_sum / frames.sum()
    spread = float(np.sqrt(max(truth_sq / frames.sum() - (mean_value**2).sum(), 0.0) / d))
    phonemes = {
        label: {
            "frames": int(frames[i]),
            "rmse": float(np.sqrt(squared[i] / (frames[i] * d))) if frames[i] else None,
        }
        for i, label in enumerate(PHONEMES)
    }
    return {
        "mean_rmse": mean_rmse,
        "truth_spread": spread,
        "relative": mean_rmse / spread if spread > 0 else float("nan"),
        "phonemes": phonemes,
    }
