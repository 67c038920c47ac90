"""Held-out scores of the transcriber against a baseline that knows only energy and pitch.

Leave-one-subject-out on a corpus: the transcriber of each fold is fitted on the other
subjects (sufficient statistics add, so each episode's features are computed once), and every
episode of the held-out subject is decoded. Scores:

``frame_accuracy``
    Share of 10 ms frames whose 14-class label is right.
``broad_accuracy``
    The same on three broad classes: silence, voiced (:data:`~synthesis.phonemes.VOICED`) and
    unvoiced sound.
``boundary_f1``
    F1 of the segment boundaries, a decoded boundary counting as a hit within 40 ms of a true
    one not yet matched (each true boundary matched at most once).
``confusion``
    Frames per (true, decoded) class.

The baseline labels each frame silence (Praat intensity below a threshold chosen on the
training subjects), voiced (Praat pitch) or unvoiced, and names each broad class by its most
frequent pseudo-phoneme in training; its labels are median-filtered over 50 ms.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synthesis.phonemes import PHONEMES, VOICED
from synthesis.transcription.augment import VoiceChange, change_voice
from synthesis.transcription.model import Transcriber, TranscriberStatistics
from synthesis.transcription.training import calibration_sample

BOUNDARY_TOLERANCE_FRAMES = 4
"""40 ms at 100 frames/s."""

Segments = list[tuple[int, int, str]]


@dataclass(frozen=True, slots=True)
class Labelled:
    """One recording's features and its true segments (frames)."""

    group: str
    features: np.ndarray
    segments: Segments
    copy: int = 0
    """0 for the recording itself, k for its k-th changed copy (trained on, never tested)."""


def frame_labels(segments: Sequence[tuple[int, int, str]], n_frames: int) -> np.ndarray:
    """Class index of every frame [shape=(T,)]; frames no segment covers are silence."""
    labels = np.zeros(n_frames, dtype=np.int64)
    for start, end, label in segments:
        labels[start:end] = PHONEMES.index(label)
    return labels


def boundaries(labels: np.ndarray) -> np.ndarray:
    """Frames where the label changes."""
    return np.flatnonzero(labels[1:] != labels[:-1]) + 1


def boundary_hits(truth: np.ndarray, found: np.ndarray, tolerance: int) -> int:
    """Found boundaries within ``tolerance`` frames of a distinct true one (greedy by time)."""
    hits, used = 0, np.zeros(truth.size, dtype=bool)
    for frame in found:
        distance = np.abs(truth - frame).astype(np.float64)
        distance[used] = np.inf
        if distance.size and distance.min() <= tolerance:
            used[int(np.argmin(distance))] = True
            hits += 1
    return hits


_BROAD = np.array([0 if p == "silence" else (1 if p in VOICED else 2) for p in PHONEMES])


@dataclass(slots=True)
class Scores:
    """Running totals of one decoder's scores."""

    frames: int = 0
    correct: int = 0
    broad_correct: int = 0
    true_boundaries: int = 0
    found_boundaries: int = 0
    hits: int = 0
    confusion: np.ndarray = field(
        default_factory=lambda: np.zeros((len(PHONEMES), len(PHONEMES)), dtype=np.int64)
    )

    def add(self, truth: np.ndarray, decoded: np.ndarray) -> None:
        self.frames += truth.size
        self.correct += int(np.sum(truth == decoded))
        self.broad_correct += int(np.sum(_BROAD[truth] == _BROAD[decoded]))
        true_b, found_b = boundaries(truth), boundaries(decoded)
        self.true_boundaries += true_b.size
        self.found_boundaries += found_b.size
        self.hits += boundary_hits(true_b, found_b, BOUNDARY_TOLERANCE_FRAMES)
        np.add.at(self.confusion, (truth, decoded), 1)

    def to_dict(self, *, confusion: bool = False) -> dict[str, Any]:
        precision = self.hits / max(self.found_boundaries, 1)
        recall = self.hits / max(self.true_boundaries, 1)
        f1 = 2 * precision * recall / max(precision + recall, 1e-12)
        out: dict[str, Any] = {
            "frames": self.frames,
            "frame_accuracy": round(self.correct / max(self.frames, 1), 4),
            "broad_accuracy": round(self.broad_correct / max(self.frames, 1), 4),
            "boundary_precision": round(precision, 4),
            "boundary_recall": round(recall, 4),
            "boundary_f1": round(f1, 4),
        }
        if confusion:
            out["confusion"] = {
                "labels": list(PHONEMES),
                "frames": self.confusion.tolist(),
            }
        return out


@dataclass(frozen=True, slots=True)
class EnergyPitchBaseline:
    """Silence / voiced / unvoiced by Praat intensity and pitch alone, named by the majority."""

    threshold_db: float
    voiced_label: int
    unvoiced_label: int

    def decode(self, features: np.ndarray) -> np.ndarray:
        from scipy.ndimage import median_filter

        from synthesis.transcription.features import FEATURE_NAMES

        level = features[:, FEATURE_NAMES.index("level_db")]
        voiced = features[:, FEATURE_NAMES.index("voiced")] > 0.5
        labels = np.where(voiced, self.voiced_label, self.unvoiced_label)
        labels = np.where(level < self.threshold_db, 0, labels)
        return np.asarray(median_filter(labels, size=5, mode="nearest"), dtype=np.int64)


def fit_baseline(training: Iterable[Labelled]) -> EnergyPitchBaseline:
    """The baseline's threshold (best frame accuracy on ``training``) and class names."""
    items = list(training)
    truth = np.concatenate([frame_labels(i.segments, i.features.shape[0]) for i in items])
    counts = np.bincount(truth, minlength=len(PHONEMES))
    voiced = max((k for k in range(len(PHONEMES)) if _BROAD[k] == 1), key=lambda k: counts[k])
    unvoiced = max((k for k in range(len(PHONEMES)) if _BROAD[k] == 2), key=lambda k: counts[k])
    features = np.vstack([i.features for i in items])

    def accuracy(threshold: float) -> float:
        decoded = EnergyPitchBaseline(threshold, voiced, unvoiced).decode(features)
        return float(np.mean(decoded == truth))

    best = max(np.arange(-60.0, -4.0, 2.0), key=accuracy)
    return EnergyPitchBaseline(float(best), voiced, unvoiced)


def fit_on(items: Iterable[Labelled], **settings: float) -> Transcriber:
    """A transcriber fitted and calibrated on ``items`` (as ``laughlab train`` does)."""
    chosen = list(items)
    statistics = TranscriberStatistics.empty()
    for item in chosen:
        statistics.add(item.features, item.segments)
    transcriber = Transcriber(**settings).fit(statistics)  # type: ignore[arg-type]
    originals = [(i.features, i.segments) for i in chosen if i.copy == 0]
    return transcriber.calibrate(calibration_sample(originals))


def score(
    items: Iterable[Labelled], transcriber: Transcriber, baseline: EnergyPitchBaseline
) -> dict[str, Any]:
    """Transcriber and baseline scores over ``items``."""
    model, simple = Scores(), Scores()
    for item in items:
        n = item.features.shape[0]
        truth = frame_labels(item.segments, n)
        model.add(truth, frame_labels(transcriber.decode(item.features), n))
        simple.add(truth, baseline.decode(item.features))
    return {"transcriber": model.to_dict(confusion=True), "baseline": simple.to_dict()}


def leave_one_group_out(items: Sequence[Labelled]) -> dict[str, Any]:
    """Every group held out in turn; scores summed over the folds."""
    model, simple = Scores(), Scores()
    for group in sorted({i.group for i in items}):
        training = [i for i in items if i.group != group]
        transcriber = fit_on(training)
        baseline = fit_baseline([i for i in training if i.copy == 0])
        for item in (i for i in items if i.group == group and i.copy == 0):
            n = item.features.shape[0]
            truth = frame_labels(item.segments, n)
            model.add(truth, frame_labels(transcriber.decode(item.features), n))
            simple.add(truth, baseline.decode(item.features))
    return {"transcriber": model.to_dict(confusion=True), "baseline": simple.to_dict()}


def corpus_items(
    corpus_dir: str | Path, *, progress: Callable[[int], None] | None = None
) -> list[Labelled]:
    """Every episode of a corpus as features and true segments, grouped by subject."""
    from synthesis.corpus import open_corpus
    from synthesis.transcription.training import AUGMENTED_COPIES, episode_features

    items = []
    for episode in open_corpus(corpus_dir).episodes():
        labelled = episode_features(episode, copies=AUGMENTED_COPIES)
        for copy, (features, segments) in enumerate(labelled):
            items.append(Labelled(episode.subject, features, segments, copy))
        if progress is not None:
            progress(1)
    return items


def labelled_recording(
    group: str,
    samples: np.ndarray,
    sample_rate: float,
    intervals: Iterable[tuple[float, float, str]],
) -> Labelled:
    """A recording with true ``(start s, end s, label)`` intervals (gaps are silence)."""
    from synthesis.prosody import extract_prosody
    from synthesis.transcription.features import frame_features

    mono = np.asarray(samples, dtype=np.float64)
    mono = mono.mean(axis=1) if mono.ndim == 2 else mono
    prosody = extract_prosody(mono - mono.mean(), sample_rate)
    features = frame_features(mono, sample_rate, prosody)
    segments = [
        (round(start * prosody.rate), round(end * prosody.rate), label)
        for start, end, label in intervals
    ]
    return Labelled(group, features, segments)


OTHER_VOICE = VoiceChange(
    factor=0.85, tilt=0.7, noise_db=-50.0, noise_colour=0.9, clip=0.5, dc=0.02
)
"""The held-out voice change, outside every range training draws from
(:func:`~synthesis.transcription.augment.random_change`): a lower, longer voice (F0 and
formants × 0.85), a brighter microphone, louder pink noise, clipping at half the peak, a DC
offset; heard at 44.1 kHz."""


def other_voice_items(
    corpus_dir: str | Path, subjects: set[str], *, change: VoiceChange = OTHER_VOICE
) -> list[Labelled]:
    """The episodes of ``subjects`` changed by ``change``, with their true segments."""
    from synthesis.audio import read_audio, resample
    from synthesis.corpus import open_corpus

    items = []
    for number, episode in enumerate(open_corpus(corpus_dir).episodes(subjects=subjects)):
        samples, rate = read_audio(episode.audio_path)
        changed = change_voice(samples, round(rate), change, seed=number)
        changed = resample(changed, round(rate), 44100)
        edges = episode.request.boundaries / change.factor
        intervals = [
            (float(edges[i]), float(edges[i + 1]), p.label)
            for i, p in enumerate(episode.request.phonemes)
        ]
        items.append(labelled_recording(episode.subject, changed, 44100, intervals))
    return items


def evaluate_transcription(
    corpus_dir: str | Path,
    *,
    external: Sequence[Labelled] = (),
    progress: Callable[[int], None] | None = None,
) -> dict[str, Any]:
    """Held-out scores of the transcriber and the baseline on ``corpus_dir``.

    ``held_out_subjects``: leave-one-subject-out. ``other_voice``: fitted on the subjects of
    one sex (one of laughlab's two voices), tested on the other sex's episodes changed by
    :func:`other_voice`. ``external``: recordings of any other origin (named by their group),
    decoded by the transcriber fitted on the whole corpus.
    """
    from synthesis.corpus import open_corpus

    corpus = open_corpus(corpus_dir)
    items = corpus_items(corpus_dir, progress=progress)
    result: dict[str, Any] = {"held_out_subjects": leave_one_group_out(items)}
    sexes = {s.id: s.sex for s in corpus.subjects}
    first = corpus.subjects[0].sex
    trained = [i for i in items if sexes[i.group] == first]
    tested = {s for s, sex in sexes.items() if sex != first}
    if trained and tested:
        changed = other_voice_items(corpus_dir, tested)
        originals = [i for i in trained if i.copy == 0]
        scores = score(changed, fit_on(trained), fit_baseline(originals))
        scores["trained_on"] = f"{first} subjects' episodes"
        scores["tested_on"] = "the other subjects' episodes changed by OTHER_VOICE"
        result["other_voice"] = scores
    if external:
        full_model = fit_on(items)
        full_baseline = fit_baseline([i for i in items if i.copy == 0])
        for group in sorted({i.group for i in external}):
            chosen = [i for i in external if i.group == group]
            result[group] = score(chosen, full_model, full_baseline)
    return {"transcription": result}
