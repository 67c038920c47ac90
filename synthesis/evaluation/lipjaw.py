"""Leave-one-subject-out evaluation of the lip/jaw models, and parameter recovery.

For each subject, every candidate is trained on the other subjects' episodes and predicts the
held-out subject's lip/jaw FAPs from its segmentation and prosody. Scores over all held-out
frames: RMSE over frames and the 22 channels (FAPU), and Pearson r per channel averaged over
the channels; and how smooth the motion is: ``jump``, the frame-to-frame change at phoneme
boundaries (RMS over the channels, mean over the boundaries, FAPU), and ``jerk``, the RMS third
difference over frames and channels (FAPU per frame³ at the corpus's frame rate). The same two
measures of the held-out motion itself are given as ``truth``. Training reuses per-subject
sufficient statistics (one pass over the corpus), merged for each fold; a second pass predicts.

Candidates (the JSON keys)
    ``cgm``: the CGM as shipped (boundary smoothing); ``cgm_mlpg``: the same with MLPG;
    ``cgm_articulatory``: the same class means followed through critically damped dynamics;
    ``cgm_unsmoothed``: the same without cross-fades (class switches at the boundary frame);
    ``phoneme_mean``: each phoneme's mean pose; ``global_linear``: one linear regression on the
    same context for every phoneme; ``intensity_threshold``: in the spirit of Niewiadomski &
    Pelachaud (2012), a fixed pose per phoneme and discrete intensity level, the level chosen
    by thresholds on the energy (:data:`~synthesis.lipjaw.context.ENERGY_BIN_EDGES`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synthesis.corpus import open_corpus
from synthesis.corpus.format import Corpus, Episode
from synthesis.errors import SynthesisError
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.lipjaw.fit import global_regression
from synthesis.lipjaw.model import LipJawModel, Smoother, fit_cgm, set_learned
from synthesis.lipjaw.smoothing import ARTICULATOR_SECONDS
from synthesis.lipjaw.statistics import CGMStatistics

Progress = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class Candidate:
    """A model configuration to score: an unfitted template, its smoother, how it is fitted."""

    name: str
    template: LipJawModel
    smoother: Smoother = "boundary"
    global_fit: bool = False
    articulator_seconds: float = ARTICULATOR_SECONDS


def standard_candidates() -> list[Candidate]:
    """The shipped CGM, its MLPG and unsmoothed variants, and the three baselines."""
    return [
        Candidate("cgm", LipJawModel()),
        Candidate("cgm_articulatory", LipJawModel(), smoother="articulatory"),
        Candidate("cgm_mlpg", LipJawModel(), smoother="mlpg"),
        Candidate("cgm_unsmoothed", LipJawModel(boundary_seconds=0.0)),
        Candidate("phoneme_mean", LipJawModel(context="none")),
        Candidate("global_linear", LipJawModel(), global_fit=True),
        Candidate("intensity_threshold", LipJawModel(context="energy_bins")),
    ]


def fit_candidate(candidate: Candidate, stats: CGMStatistics) -> LipJawModel:
    """Fit ``candidate`` on ``stats`` (which must use its context)."""
    template = candidate.template
    model = fit_cgm(
        stats,
        ridge=template.ridge,
        prior_frames=template.prior_frames,
        context=template.context,
        boundary_seconds=template.boundary_seconds,
    )
    if candidate.global_fit:
        from synthesis.lipjaw.fit import CGMParameters

        Z = global_regression(stats, ridge=template.ridge)
        k = stats.n_classes
        shared = CGMParameters(
            np.repeat(Z[None], k, axis=0),
            np.repeat(np.eye(Z.shape[0])[None], k, axis=0),
            np.repeat(Z[None], 2, axis=0),
            np.zeros(k),
        )
        set_learned(model, shared, stats.counts)
    return model


@dataclass
class Smoothness:
    """Streaming accumulators of the jump at phoneme boundaries and of the jerk."""

    jump_sum: float = 0.0
    jumps: int = 0
    jerk_sse: float = 0.0
    jerk_n: int = 0

    def add(self, values: np.ndarray, boundaries: np.ndarray) -> None:
        """``values`` [shape=(T, d)]; ``boundaries``: frames that start a new phoneme."""
        steps = np.sqrt(np.mean(np.diff(values, axis=0) ** 2, axis=1))  # step into frame t + 1
        inside = boundaries[(boundaries >= 1) & (boundaries < values.shape[0])]
        self.jump_sum += float(steps[inside - 1].sum())
        self.jumps += inside.size
        if values.shape[0] > 3:
            third = np.diff(values, n=3, axis=0)
            self.jerk_sse += float((third**2).sum())
            self.jerk_n += third.size

    def result(self) -> dict[str, float]:
        return {
            "jump": self.jump_sum / max(self.jumps, 1),
            "jerk": float(np.sqrt(self.jerk_sse / max(self.jerk_n, 1))),
        }


@dataclass
class Scores:
    """Streaming accumulators of squared error, of the per-channel correlation sums and of the
    prediction's smoothness."""

    sse: float = 0.0
    n: int = 0
    sums: np.ndarray = field(default_factory=lambda: np.zeros((5, len(LIP_JAW_CHANNELS))))
    smoothness: Smoothness = field(default_factory=Smoothness)

    def add(self, truth: np.ndarray, predicted: np.ndarray, boundaries: np.ndarray) -> None:
        """One episode; ``boundaries``: its frames that start a new phoneme."""
        self.smoothness.add(predicted, boundaries)
        self.sse += float(((truth - predicted) ** 2).sum())
        self.n += truth.shape[0]
        self.sums += np.stack(
            [
                truth.sum(0),
                predicted.sum(0),
                (truth**2).sum(0),
                (predicted**2).sum(0),
                (truth * predicted).sum(0),
            ]
        )

    def result(self) -> dict[str, float]:
        n = max(self.n, 1)
        sx, sp, sxx, spp, sxp = self.sums / n
        covariance = sxp - sx * sp
        spread = np.sqrt(np.maximum(sxx - sx**2, 0) * np.maximum(spp - sp**2, 0))
        # A constant prediction (a channel the model never moves) has no correlation: r = 0.
        r = np.divide(covariance, spread, out=np.zeros_like(spread), where=spread > 1e-12)
        return {
            "rmse": float(np.sqrt(self.sse / (n * len(LIP_JAW_CHANNELS)))),
            "r": float(r.mean()),
            **self.smoothness.result(),
        }


def subject_statistics(
    corpus: Corpus, contexts: Iterable[str], *, progress: Progress | None = None
) -> dict[str, dict[str, CGMStatistics]]:
    """context → subject → statistics of that subject's episodes (one pass over the corpus)."""
    templates = {kind: LipJawModel(context=kind) for kind in contexts}  # type: ignore[arg-type]
    out: dict[str, dict[str, CGMStatistics]] = {kind: {} for kind in templates}
    for episode in corpus.episodes():
        for kind, template in templates.items():
            stats = template.statistics([episode])
            have = out[kind].get(episode.subject)
            out[kind][episode.subject] = stats if have is None else have.merge(stats)
        if progress is not None:
            progress(episode.id)
    return out


def _merge(stats: Iterable[CGMStatistics]) -> CGMStatistics:
    items = list(stats)
    merged = items[0]
    for item in items[1:]:
        merged = merged.merge(item)
    return merged


def _predict(model: LipJawModel, episode: Episode, candidate: Candidate) -> tuple[np.ndarray, ...]:
    truth = episode.motion.select(LIP_JAW_CHANNELS).values
    predicted = model.predict(
        episode.request,
        fps=episode.motion.fps,
        smoother=candidate.smoother,
        articulator_seconds=candidate.articulator_seconds,
    ).values
    n = min(truth.shape[0], predicted.shape[0])
    return truth[:n], predicted[:n]


def boundary_frames(episode: Episode) -> np.ndarray:
    """The frames that show the first instant of a new phoneme (frame i shows t = i / fps)."""
    fps = episode.motion.fps
    inner = np.asarray(episode.request.boundaries[1:-1])
    return np.unique(np.ceil(inner * fps - 1e-9).astype(int))


def loso_scores(
    corpus_dir: str | Path,
    candidates: list[Candidate],
    *,
    progress: Progress | None = None,
) -> dict[str, dict[str, float]]:
    """Leave-one-subject-out RMSE and r of each candidate, keyed by candidate name."""
    corpus = open_corpus(corpus_dir)
    if len(corpus.subjects) < 2:
        raise SynthesisError(
            f"{corpus.root}: leave-one-subject-out needs at least 2 subjects "
            f"(got {len(corpus.subjects)})"
        )
    per_subject = subject_statistics(
        corpus, {c.template.context for c in candidates}, progress=progress
    )
    scores = {c.name: Scores() for c in candidates}
    held_out = Smoothness()
    for subject in corpus.subject_ids:
        fitted = {}
        for candidate in candidates:
            by_subject = per_subject[candidate.template.context]
            others = [s for key, s in by_subject.items() if key != subject]
            if not others:
                raise SynthesisError(f"{corpus.root}: only subject {subject!r} has episodes")
            fitted[candidate.name] = fit_candidate(candidate, _merge(others))
        for episode in corpus.episodes(subjects={subject}):
            boundaries = boundary_frames(episode)
            held_out.add(episode.motion.select(LIP_JAW_CHANNELS).values, boundaries)
            for candidate in candidates:
                truth, predicted = _predict(fitted[candidate.name], episode, candidate)
                scores[candidate.name].add(truth, predicted, boundaries)
            if progress is not None:
                progress(episode.id)
    result: dict[str, dict[str, float]] = {name: s.result() for name, s in scores.items()}
    result["truth"] = held_out.result()
    return result


def evaluate_lipjaw(corpus_dir: str | Path, *, progress: Progress | None = None) -> dict[str, Any]:
    """Held-out scores of the lip/jaw CGM against baselines, and recovery on a simulated corpus.

    Returns
    -------
    dict
        ``{"lip_jaw": {"cgm": {"rmse", "r"}, "cgm_mlpg": ..., "phoneme_mean": ...,
        "global_linear": ..., "intensity_threshold": ...}}`` plus, for a corpus with a
        ``truth.npz`` (a simulated one), ``"lip_jaw_recovery"`` (see :func:`recovery`).
    """
    from synthesis.evaluation.recovery import recovery, truth_path

    result: dict[str, Any] = {
        "lip_jaw": loso_scores(corpus_dir, standard_candidates(), progress=progress)
    }
    truth = truth_path(corpus_dir)
    if truth is not None:
        result["lip_jaw_recovery"] = recovery(corpus_dir, truth)
    return result


def scores_table(result: Mapping[str, Mapping[str, float]]) -> str:
    """A readable table of ``{name: {"rmse", "r", "jump", "jerk"}}`` (``truth``: the last two)."""
    width = max(len(name) for name in result)
    header = f"{'model':<{width}}  {'RMSE (FAPU)':>11}  {'r':>6}  {'jump':>6}  {'jerk':>6}"
    lines = [header]  # the docs' table
    for name, score in result.items():
        rmse = f"{score['rmse']:>11.2f}" if "rmse" in score else f"{'-':>11}"
        r = f"{score['r']:>6.3f}" if "r" in score else f"{'-':>6}"
        smooth = "".join(
            f"  {score[k]:>6.2f}" if k in score else f"  {'-':>6}" for k in ("jump", "jerk")
        )
        lines.append(f"{name:<{width}}  {rmse}  {r}{smooth}")
    return "\n".join(lines)


def setting_candidates() -> list[Candidate]:
    """The comparison behind the shipped settings (``docs/lip-jaw-model.md``): each context,
    then the back-off weight, the ridge and the boundary cross-fade around the defaults."""
    from synthesis.lipjaw.context import CONTEXT_KINDS

    candidates = [Candidate(f"context={kind}", LipJawModel(context=kind)) for kind in CONTEXT_KINDS]
    candidates += [
        Candidate(f"prior_frames={tau:g}", LipJawModel(prior_frames=tau))
        for tau in (0.0, 2.0, 5.0, 25.0, 100.0)
    ]
    candidates += [
        Candidate(f"ridge={ridge:g}", LipJawModel(ridge=ridge)) for ridge in (0.0, 0.1, 10.0)
    ]
    candidates += [
        Candidate(f"boundary_seconds={b:g}", LipJawModel(boundary_seconds=b))
        for b in (0.0, 0.01, 0.02, 0.04, 0.08)
    ]
    candidates += [
        Candidate(
            f"articulator_seconds={tau:g}",
            LipJawModel(),
            smoother="articulatory",
            articulator_seconds=tau,
        )
        for tau in (0.006, 0.009, 0.012, 0.015, 0.02, 0.025)
    ]
    return candidates
