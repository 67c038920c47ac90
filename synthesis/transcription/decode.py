"""Segmental Viterbi decoding of a hidden semi-Markov model (explicit durations per class).

A pure function over arrays, the numerical core of :class:`~synthesis.transcription.Transcriber`:
the best labelling of ``T`` frames into segments maximises

    log π(k₁) + Σ_u [log A(k_{u-1}, k_u)] + Σ_u [log p_dur(d_u | k_u) + Σ_{t ∈ u} e_t(k_u)]

over every segmentation, with each segment at most ``D`` frames long. The search runs once over
the frames, keeping for each end frame and class the best segment ending there: O(T·D·K) time.
"""

from __future__ import annotations

import numpy as np

from synthesis.errors import SynthesisError


def viterbi_segments(
    emission: np.ndarray,
    log_duration: np.ndarray,
    log_transition: np.ndarray,
    log_initial: np.ndarray,
) -> list[tuple[int, int, int]]:
    """The most probable segmentation of ``T`` frames into ``(start, end, class)`` segments.

    Parameters
    ----------
    emission : np.ndarray [shape=(T, K)]
        Log-likelihood of each frame under each class.
    log_duration : np.ndarray [shape=(K, D)]
        ``log_duration[k, d - 1]``: log-probability that a segment of class ``k`` lasts ``d``
        frames (``-inf`` allowed).
    log_transition : np.ndarray [shape=(K, K)]
        Log-probability of class ``j`` followed by ``k`` (row ``j``).
    log_initial : np.ndarray [shape=(K,)]
        Log-probability of the first segment's class.

    Returns
    -------
    list of (int, int, int)
        Contiguous segments covering ``0..T`` (end exclusive), in time order. Empty for T = 0.
    """
    n_frames, n_classes = emission.shape
    if log_duration.shape[0] != n_classes or log_transition.shape != (n_classes, n_classes):
        raise SynthesisError(
            f"shapes disagree: emission {emission.shape}, durations {log_duration.shape}, "
            f"transitions {log_transition.shape}"
        )
    if n_frames == 0:
        return []
    longest = log_duration.shape[1]
    cumulative = np.vstack([np.zeros(n_classes), np.cumsum(emission, axis=0)])
    enter = np.full((n_frames + 1, n_classes), -np.inf)
    enter[0] = log_initial
    came_from = np.zeros((n_frames + 1, n_classes), dtype=np.int64)
    best_length = np.zeros((n_frames + 1, n_classes), dtype=np.int64)
    final = np.full(n_classes, -np.inf)
    duration_by_length = log_duration.T  # row d - 1
    for end in range(1, n_frames + 1):
        lengths = min(longest, end)
        starts = end - np.arange(1, lengths + 1)
        scores = (
            enter[starts] + duration_by_length[:lengths] + (cumulative[end] - cumulative[starts])
        )
        choice = np.argmax(scores, axis=0)
        final = scores[choice, np.arange(n_classes)]
        best_length[end] = choice + 1
        if end < n_frames:
            moves = final[:, None] + log_transition
            came_from[end] = np.argmax(moves, axis=0)
            enter[end] = moves[came_from[end], np.arange(n_classes)]
    return _backtrack(final, best_length, came_from, n_frames)


def _backtrack(
    final: np.ndarray, best_length: np.ndarray, came_from: np.ndarray, n_frames: int
) -> list[tuple[int, int, int]]:
    segments = []
    label, end = int(np.argmax(final)), n_frames
    while end > 0:
        start = end - int(best_length[end, label])
        segments.append((start, end, label))
        if start > 0:
            label = int(came_from[start, label])
        end = start
    return segments[::-1]


def merge_runs(segments: list[tuple[int, int, int]]) -> list[tuple[int, int, int]]:
    """Join neighbouring segments of one class (a long segment decoded as several)."""
    merged: list[tuple[int, int, int]] = []
    for start, end, label in segments:
        if merged and merged[-1][2] == label:
            merged[-1] = (merged[-1][0], end, label)
        else:
            merged.append((start, end, label))
    return merged
