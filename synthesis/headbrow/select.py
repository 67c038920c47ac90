"""Choosing one library segment per pseudo-phoneme: exact Viterbi, the paper's greedy, random.

Viterbi is the exact minimum of eq. 4 by dynamic programming. With ``c_k(j)`` the cheapest
cost of a sequence ending in candidate ``j`` of phoneme ``k``::

    c_k(j) = γ C_dur(d_j, d(p_k)) + min_i [c_{k−1}(i) + (1 − γ) ‖last_i − first_j‖²]

The join costs ``‖last_i − first_j‖²`` do not depend on the request: they are prepared once
per pair of classes (:mod:`synthesis.headbrow.joins`, kept with the library), so a request's
step is additions and minima, bounded so that most pairs need no look at all.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

import numpy as np

from synthesis.compiled import compiled
from synthesis.errors import SynthesisError
from synthesis.headbrow.costs import check_gamma, duration_cost, sequence_costs, total_cost
from synthesis.headbrow.joins import forward_steps
from synthesis.headbrow.library import ClassView, SegmentLibrary
from synthesis.model import LaughRequest

Method = Literal["viterbi", "greedy", "random"]
METHODS: Final[tuple[Method, ...]] = ("viterbi", "greedy", "random")

DEFAULT_GAMMA: Final[float] = 0.95
"""Weight of the duration cost in eq. 4 (continuity gets 1 − γ); see docs/head-brow-body.md.

Chosen on the default corpus's leave-one-subject-out evaluation: at 0.95 the mean duration
error (29 ms) stays under one 25-fps frame, so stretching is small as the paper wants, while
the mean join jump (0.54 normalised units) is 86 % below random choice and within 50 % of the
γ = 0.5 value. Higher γ halves the duration error but makes joins much worse; lower γ buys
little continuity for much more stretching.
"""


@dataclass(frozen=True, slots=True)
class Selection:
    """The chosen segments for a request and their cost under eq. 4.

    Attributes
    ----------
    indices : tuple of int [shape=(K,)]
        Library segment chosen for each phoneme.
    cost : float
        Eq. 4 for this sequence.
    duration_costs : tuple of float [shape=(K,)]
        ``C_dur(d(s_u), d(p_u))`` (eq. 7, unweighted).
    continuity_costs : tuple of float [shape=(K − 1,)]
        ``C_cont(s_{u−1}, s_u)`` (eq. 8, unweighted, normalised units).
    gamma : float
    method : str
    """

    indices: tuple[int, ...]
    cost: float
    duration_costs: tuple[float, ...]
    continuity_costs: tuple[float, ...]
    gamma: float
    method: str

    @property
    def duration_cost(self) -> float:
        """Eq. 5 without γ: the summed duration costs."""
        return float(sum(self.duration_costs))

    @property
    def continuity_cost(self) -> float:
        """Eq. 6 without 1 − γ: the summed continuity costs."""
        return float(sum(self.continuity_costs))


def select_segments(
    library: SegmentLibrary,
    request: LaughRequest,
    *,
    gamma: float = DEFAULT_GAMMA,
    method: Method = "viterbi",
    seed: int = 0,
) -> Selection:
    """Choose one segment per phoneme of ``request``.

    Parameters
    ----------
    library : SegmentLibrary
    request : LaughRequest
    gamma : float
        In [0, 1]: weight of the duration cost (eq. 5) against continuity (eq. 6).
    method : {"viterbi", "greedy", "random"}
        ``viterbi``: the exact minimum of eq. 4. ``greedy``: the paper's left-to-right local
        choice. ``random``: a uniform draw per phoneme (a baseline).
    seed : int
        Seeds ``random``; the other methods are deterministic.

    Returns
    -------
    Selection
    """
    weight = check_gamma(gamma)
    if method not in METHODS:
        raise SynthesisError(f"selection method {method!r} is not one of {', '.join(METHODS)}")
    views = [library.view(label) for label in request.labels]
    durations = np.array([p.duration for p in request.phonemes])
    if method == "viterbi":
        local = _viterbi(library, request.labels, durations, weight)
    elif method == "greedy":
        local = _greedy(views, durations, weight)
    else:
        generator = np.random.default_rng(seed)
        local = [int(generator.integers(v.indices.size)) for v in views]
    indices = tuple(int(v.indices[j]) for v, j in zip(views, local, strict=True))
    return scored_selection(library, request, indices, gamma=weight, method=method)


def scored_selection(
    library: SegmentLibrary,
    request: LaughRequest,
    indices: tuple[int, ...],
    *,
    gamma: float = DEFAULT_GAMMA,
    method: str,
) -> Selection:
    """The :class:`Selection` of chosen library ``indices``, with their eq. 4 costs."""
    weight = check_gamma(gamma)
    durations = np.array([p.duration for p in request.phonemes])
    dur, cont = sequence_costs(library, indices, durations)
    return Selection(
        indices=tuple(int(i) for i in indices),
        cost=total_cost(dur, cont, weight),
        duration_costs=tuple(dur.tolist()),
        continuity_costs=tuple(cont.tolist()),
        gamma=weight,
        method=method,
    )


def _greedy(views: list[ClassView], durations: np.ndarray, gamma: float) -> list[int]:
    """Left to right, each segment minimising γ C_dur + (1 − γ) C_cont to the previous one."""
    chosen: list[int] = []
    for k, target in enumerate(weighted_duration_costs(views, durations, gamma)):
        previous = views[k - 1].last[chosen[-1]] if k else None
        chosen.append(greedy_choice(views[k], target, previous, 1.0 - gamma))
    return chosen


def greedy_choice(
    view: ClassView, target: np.ndarray, previous: np.ndarray | None, weight: float
) -> int:
    """The candidate of ``view`` minimising ``target_j + weight ‖first_j − previous‖²`` (the
    first one on equal values); ``previous=None``: ``target_j`` alone."""
    if previous is None:
        return int(np.argmin(target))
    choice: int = compiled(greedy_loop)(view.first, target, previous, float(weight))
    return choice


def greedy_loop(first: np.ndarray, target: np.ndarray, previous: np.ndarray, weight: float) -> int:
    """The loop of :func:`greedy_choice` (compiled by numba; this is also its plain form)."""
    best = 0
    top = np.inf
    for j in range(first.shape[0]):
        join = 0.0
        for channel in range(first.shape[1]):
            difference = first[j, channel] - previous[channel]
            join += difference * difference
        total = target[j] + weight * join
        if total < top:
            top = total
            best = j
    return best


def weighted_duration_costs(
    views: list[ClassView], durations: np.ndarray, gamma: float
) -> list[np.ndarray]:
    """``γ C_dur(d_j, d(p_k))`` for every candidate ``j`` of every phoneme ``k`` (one pass)."""
    sizes = [v.durations.size for v in views]
    wanted = np.repeat(durations, sizes)
    every = gamma * duration_cost(np.concatenate([v.durations for v in views]), wanted)
    ends = np.cumsum(sizes).tolist()
    return [every[end - size : end] for end, size in zip(ends, sizes, strict=True)]


def _viterbi(
    library: SegmentLibrary, labels: tuple[str, ...], durations: np.ndarray, gamma: float
) -> list[int]:
    """The candidates minimising eq. 4 exactly, by dynamic programming over the phonemes."""
    views = [library.view(label) for label in labels]
    targets = weighted_duration_costs(views, durations, gamma)
    tables = [library.joins(labels[k - 1], labels[k]) for k in range(1, len(views))]
    backpointers, cost = forward_steps(tables, targets[1:], targets[0], 1.0 - gamma)
    path = [int(np.argmin(cost))]
    for best in reversed(backpointers):
        path.append(int(best[path[-1]]))
    return path[::-1]
