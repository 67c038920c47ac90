"""The transcriber: per-class Gaussians over frame features, durations and transitions.

A hidden semi-Markov model whose states are the 14 pseudo-phonemes. Each class emits frames
from one full-covariance Gaussian over the standardized features of
:mod:`synthesis.transcription.features`; its segments last a log-normal number of frames; one
class follows another with the corpus's bigram probabilities. Training needs only sums
(:class:`TranscriberStatistics`), so a corpus of any size trains in fixed memory, as the lip/jaw
models do; a class with little data backs off to the pooled Gaussian and duration.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Self

import numpy as np
from threadpoolctl import threadpool_limits

from synthesis.errors import SynthesisError
from synthesis.phonemes import PHONEMES, phoneme_index
from synthesis.transcription.decode import merge_runs, viterbi_segments
from synthesis.transcription.features import FEATURE_NAMES

Segments = list[tuple[int, int, str]]
N_CLASSES = len(PHONEMES)
N_FEATURES = len(FEATURE_NAMES)
FORMAT_VERSION = 1
LIKELIHOOD_RANGE = 40.0
"""Frame log-likelihoods are floored this far (nats) below the frame's best class."""
_LEARNED = (
    "feature_mean_",
    "feature_scale_",
    "means_",
    "covariances_",
    "log_duration_",
    "log_transition_",
    "log_initial_",
    "counts_",
    "boundary_shift_",
)


@dataclass(slots=True)
class TranscriberStatistics:
    """Sufficient statistics of labelled frames and segments (mergeable by addition)."""

    counts: np.ndarray  # (K,) frames per class
    sums: np.ndarray  # (K, F)
    products: np.ndarray  # (K, F, F)
    segments: np.ndarray  # (K,) segments per class
    log_duration_sum: np.ndarray  # (K,) Σ log(frames)
    log_duration_squares: np.ndarray  # (K,)
    transitions: np.ndarray  # (K, K) class j followed by k
    initial: np.ndarray  # (K,)

    @classmethod
    def empty(cls) -> TranscriberStatistics:
        k, f = N_CLASSES, N_FEATURES
        return cls(
            np.zeros(k), np.zeros((k, f)), np.zeros((k, f, f)), np.zeros(k),
            np.zeros(k), np.zeros(k), np.zeros((k, k)), np.zeros(k),
        )  # fmt: skip

    def add(self, features: np.ndarray, segments: Sequence[tuple[int, int, str]]) -> None:
        """Add one recording: its features [shape=(T, F)] and ``(start, end, label)`` frames."""
        if features.shape[1:] != (N_FEATURES,):
            raise SynthesisError(f"features must have {N_FEATURES} columns, got {features.shape}")
        previous = None
        for start, end, label in segments:
            k = phoneme_index(label)
            rows = features[max(0, start) : min(end, features.shape[0])]
            self.counts[k] += rows.shape[0]
            self.sums[k] += rows.sum(axis=0)
            self.products[k] += rows.T @ rows
            length = max(1, end - start)
            self.segments[k] += 1
            self.log_duration_sum[k] += np.log(length)
            self.log_duration_squares[k] += np.log(length) ** 2
            if previous is None:
                self.initial[k] += 1
            else:
                self.transitions[previous, k] += 1
            previous = k


class Transcriber:
    """Pseudo-phoneme segmentation of a recording's frame features (an HSMM).

    Parameters
    ----------
    max_frames : int
        Longest segment decoded at once (longer silences are decoded as several and joined).
    emission_weight : float
        Scale of the frames' log-likelihoods against durations and transitions (frames 10 ms
        apart are far from independent; 1 would let them outvote every duration).
    shrinkage : float
        Share of each class's covariance taken from the pooled covariance.
    min_frames : int
        Fewer frames than this: the class backs off to the pooled Gaussian entirely.
    """

    def __init__(
        self,
        *,
        max_frames: int = 150,
        emission_weight: float = 0.35,
        shrinkage: float = 0.1,
        min_frames: int = 30,
    ) -> None:
        self.max_frames = max_frames
        self.emission_weight = emission_weight
        self.shrinkage = shrinkage
        self.min_frames = min_frames

    @property
    def fitted(self) -> bool:
        return all(hasattr(self, name) for name in _LEARNED)

    def fit(self, statistics: TranscriberStatistics) -> Self:
        """Learn every part from ``statistics``; returns ``self``."""
        total = float(statistics.counts.sum())
        if total < 2:
            raise SynthesisError(f"the transcriber needs labelled frames (got {total:.0f})")
        mean = statistics.sums.sum(axis=0) / total
        second = statistics.products.sum(axis=0) / total
        scale = np.sqrt(np.maximum(np.diag(second) - mean**2, 1e-6))
        self.feature_mean_, self.feature_scale_ = mean, scale
        self.means_, self.covariances_ = _gaussians(statistics, mean, scale, self)
        self.log_duration_ = _durations(statistics, self.max_frames)
        # A class the corpus (nearly) never shows cannot be learned: it is never decoded,
        # rather than let its pooled Gaussian collect every unusual frame.
        known = (statistics.counts >= self.min_frames).astype(np.float64)
        with np.errstate(divide="ignore"):
            self.log_transition_ = _log_normalized((statistics.transitions + 0.1) * known, axis=1)
            self.log_initial_ = _log_normalized((statistics.initial + 0.1) * known, axis=0)
        self.counts_ = statistics.counts.copy()
        self.boundary_shift_ = np.zeros(2)
        self._prepare()
        return self

    def calibrate(self, recordings: Iterable[tuple[np.ndarray, Segments]]) -> Self:
        """Learn how late the decoder puts the ends and starts of silences; returns ``self``.

        A room's reverberation and Praat's analysis windows carry a call on into the silence
        after it, so decoded sound→silence boundaries fall tens of milliseconds after the true
        ones. The median offsets on ``recordings`` (features and true segments) become
        ``boundary_shift_`` (frames: into silence, out of silence), taken back at decoding.
        """
        self._check_fitted()
        self.boundary_shift_ = np.zeros(2)
        offsets: tuple[list[int], list[int]] = ([], [])
        for features, segments in recordings:
            found = _silence_edges(self.decode(features))
            for edge, kind in _silence_edges(list(segments)):
                near = [b - edge for b, k in found if k == kind and abs(b - edge) <= 10]
                if near:
                    offsets[kind].append(min(near, key=abs))
        self.boundary_shift_ = np.array([float(np.median(o)) if o else 0.0 for o in offsets])
        return self

    def _prepare(self) -> None:
        self._cholesky = np.linalg.cholesky(self.covariances_)
        self._log_norm = np.sum(np.log(np.diagonal(self._cholesky, axis1=1, axis2=2)), axis=1)

    def emission(self, features: np.ndarray) -> np.ndarray:
        """Log-likelihood of each frame under each class [shape=(T, K)]."""
        self._check_fitted()
        standard = (features - self.feature_mean_) / self.feature_scale_
        out = np.empty((standard.shape[0], N_CLASSES))
        # Small systems: one BLAS thread beats several fighting over the cores.
        with threadpool_limits(limits=1, user_api="blas"):
            for k in range(N_CLASSES):
                centred = (standard - self.means_[k]).T
                z = np.linalg.solve(self._cholesky[k], centred)
                out[:, k] = -0.5 * np.sum(z * z, axis=0) - self._log_norm[k]
        return out - 0.5 * N_FEATURES * np.log(2 * np.pi)

    def decode(self, features: np.ndarray) -> list[tuple[int, int, str]]:
        """The most probable ``(start frame, end frame, label)`` segments of ``features``."""
        emission = self.emission(np.asarray(features, dtype=np.float64))
        # One odd frame (a click of the microphone) must not veto a whole segment.
        emission = np.maximum(emission, emission.max(axis=1, keepdims=True) - LIKELIHOOD_RANGE)
        segments = viterbi_segments(
            self.emission_weight * emission,
            self.log_duration_,
            self.log_transition_,
            self.log_initial_,
        )
        labelled = [(s, e, PHONEMES[k]) for s, e, k in merge_runs(segments)]
        return _shifted(labelled, np.rint(self.boundary_shift_).astype(int))

    def to_arrays(self) -> dict[str, np.ndarray]:
        self._check_fitted()
        arrays = {name: np.asarray(getattr(self, name)) for name in _LEARNED}
        settings = (self.max_frames, self.emission_weight, self.shrinkage, self.min_frames)
        arrays["settings"] = np.array(settings, dtype=np.float64)
        arrays["features"] = np.array(FEATURE_NAMES)
        arrays["version"] = np.array(FORMAT_VERSION)
        return arrays

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> Transcriber:
        if int(arrays["version"]) != FORMAT_VERSION:
            raise SynthesisError(f"transcriber version {int(arrays['version'])} is not supported")
        if tuple(str(n) for n in arrays["features"]) != FEATURE_NAMES:
            raise SynthesisError("transcriber was trained on other features; retrain it")
        max_frames, weight, shrinkage, min_frames = (float(v) for v in arrays["settings"])
        model = cls(
            max_frames=int(max_frames),
            emission_weight=weight,
            shrinkage=shrinkage,
            min_frames=int(min_frames),
        )
        shapes = {
            "feature_mean_": (N_FEATURES,),
            "feature_scale_": (N_FEATURES,),
            "means_": (N_CLASSES, N_FEATURES),
            "covariances_": (N_CLASSES, N_FEATURES, N_FEATURES),
            "log_duration_": (N_CLASSES, int(max_frames)),
            "log_transition_": (N_CLASSES, N_CLASSES),
            "log_initial_": (N_CLASSES,),
            "counts_": (N_CLASSES,),
            "boundary_shift_": (2,),
        }
        for name, shape in shapes.items():
            value = np.asarray(arrays[name], dtype=np.float64)
            if value.shape != shape:
                raise SynthesisError(f"{name} has shape {value.shape}, expected {shape}")
            setattr(model, name, value)
        model._prepare()
        return model

    def _check_fitted(self) -> None:
        if not self.fitted:
            raise SynthesisError("the transcriber is not fitted (call fit first)")


def _gaussians(
    statistics: TranscriberStatistics, mean: np.ndarray, scale: np.ndarray, model: Transcriber
) -> tuple[np.ndarray, np.ndarray]:
    """Class means and covariances in standardized units, shrunk to the pooled covariance."""
    counts = statistics.counts
    outer = np.outer(scale, scale)
    sums = (statistics.sums - counts[:, None] * mean) / scale
    products = (
        statistics.products
        - statistics.sums[:, :, None] * mean[None, None, :]
        - mean[None, :, None] * statistics.sums[:, None, :]
        + counts[:, None, None] * np.outer(mean, mean)
    ) / outer
    total = counts.sum()
    pooled_cov = products.sum(axis=0) / total - np.outer(sums.sum(0), sums.sum(0)) / total**2
    means = np.zeros((N_CLASSES, N_FEATURES))
    covariances = np.empty((N_CLASSES, N_FEATURES, N_FEATURES))
    ridge = 1e-3 * np.eye(N_FEATURES)
    for k in range(N_CLASSES):
        if counts[k] < model.min_frames:
            means[k] = sums.sum(axis=0) / total
            covariances[k] = pooled_cov + ridge
            continue
        means[k] = sums[k] / counts[k]
        own = products[k] / counts[k] - np.outer(means[k], means[k])
        weight = model.shrinkage
        covariances[k] = (1 - weight) * own + weight * pooled_cov + ridge
    return means, covariances


def _durations(statistics: TranscriberStatistics, max_frames: int) -> np.ndarray:
    """Discretized log-normal duration log-probabilities [shape=(K, max_frames)]."""
    n = statistics.segments
    pooled_mu = statistics.log_duration_sum.sum() / max(n.sum(), 1)
    pooled_var = statistics.log_duration_squares.sum() / max(n.sum(), 1) - pooled_mu**2
    frames = np.arange(1, max_frames + 1, dtype=np.float64)
    out = np.empty((N_CLASSES, max_frames))
    for k in range(N_CLASSES):
        # Five segments' worth of the pooled model as a prior keeps rare classes sensible.
        prior = 5.0
        mu = (statistics.log_duration_sum[k] + prior * pooled_mu) / (n[k] + prior)
        second = (statistics.log_duration_squares[k] + prior * (pooled_var + pooled_mu**2)) / (
            n[k] + prior
        )
        sigma = np.sqrt(max(second - mu**2, 0.3**2))
        density = np.exp(-((np.log(frames) - mu) ** 2) / (2 * sigma**2)) / frames
        # A floor for durations the corpus never shows: real laughs stretch them.
        probability = 0.99 * density / density.sum() + 0.01 / max_frames
        out[k] = np.log(probability)
    return out


def _silence_edge(before: str, after: str) -> int | None:
    """0 for a boundary into silence, 1 out of it, None between two sounds."""
    if after == "silence" and before != "silence":
        return 0
    if before == "silence" and after != "silence":
        return 1
    return None


def _silence_edges(segments: Segments) -> list[tuple[int, int]]:
    """``(frame, kind)`` of each boundary into (0) or out of (1) silence."""
    edges = []
    for first, second in itertools.pairwise(segments):
        kind = _silence_edge(first[2], second[2])
        if kind is not None:
            edges.append((first[1], kind))
    return edges


def _shifted(segments: Segments, shift: np.ndarray) -> Segments:
    """Boundaries into silence moved ``shift[0]`` frames earlier, out of it ``shift[1]``."""
    edges = [start for start, _, _ in segments] + [segments[-1][1]] if segments else []
    for i in range(1, len(segments)):
        kind = _silence_edge(segments[i - 1][2], segments[i][2])
        if kind is None:
            continue
        moved = edges[i] - int(shift[kind])
        # Every segment keeps at least one frame.
        edges[i] = min(max(moved, edges[i - 1] + 1), edges[i + 1] - 1)
    return [(edges[i], edges[i + 1], seg[2]) for i, seg in enumerate(segments)]


def _log_normalized(counts: np.ndarray, *, axis: int) -> np.ndarray:
    return np.log(counts / counts.sum(axis=axis, keepdims=True))
