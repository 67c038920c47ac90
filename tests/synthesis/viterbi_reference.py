"""The exact Viterbi as it was before the join tables: a slow reference for the tests.

It computes every pairwise continuity cost of each step anew through one matrix product
(‖a − b‖² = ‖a‖² + ‖b‖² − 2a·b), so it shares nothing with the join tables of
:mod:`synthesis.headbrow.joins` but the class views; its choices are what the tables must give.
"""

from __future__ import annotations

import numpy as np

from synthesis.headbrow.costs import duration_cost
from synthesis.headbrow.library import ClassView, SegmentLibrary
from synthesis.model import LaughRequest

_BLOCK_ENTRIES = 1 << 21


def reference_viterbi(
    library: SegmentLibrary, request: LaughRequest, gamma: float
) -> tuple[int, ...]:
    """Library indices of the exact minimum of eq. 4, by the matrix-product Viterbi."""
    views = [library.view(label) for label in request.labels]
    durations = np.array([p.duration for p in request.phonemes])
    cost = gamma * duration_cost(views[0].durations, durations[0])
    backpointers = []
    for k in range(1, len(views)):
        best, through = reference_predecessors(views[k - 1], views[k], cost, 1.0 - gamma)
        backpointers.append(best)
        cost = through + gamma * duration_cost(views[k].durations, durations[k])
    path = [int(np.argmin(cost))]
    for best in reversed(backpointers):
        path.append(int(best[path[-1]]))
    local = path[::-1]
    return tuple(int(v.indices[j]) for v, j in zip(views, local, strict=True))


def reference_predecessors(
    previous: ClassView, current: ClassView, cost: np.ndarray, weight: float
) -> tuple[np.ndarray, np.ndarray]:
    """For each current candidate j: argmin_i and min_i of cost_i + w‖last_i − first_j‖²."""
    n = current.indices.size
    if weight == 0.0:
        i = int(np.argmin(cost))
        return np.full(n, i), np.full(n, cost[i])
    base = cost + weight * np.einsum("ij,ij->i", previous.last, previous.last)
    shift = float(base.min())
    first_ones = np.hstack([current.first, np.ones((n, 1))])
    right = np.vstack([previous.last.T * (-2.0 * weight), (base - shift)[None, :]])
    best = np.empty(n, dtype=np.int64)
    value = np.empty(n)
    block = max(1, _BLOCK_ENTRIES // max(1, previous.indices.size))
    for start in range(0, n, block):
        stop = min(n, start + block)
        pair = first_ones[start:stop] @ right
        columns = np.argmin(pair, axis=1)
        best[start:stop] = columns
        value[start:stop] = np.take_along_axis(pair, columns[:, None], axis=1)[:, 0]
    value += shift
    value += weight * np.einsum("ij,ij->i", current.first, current.first)
    return best, value
