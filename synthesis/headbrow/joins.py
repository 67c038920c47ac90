"""Continuity costs between the segments of two classes, prepared once for the exact Viterbi.

The continuity cost (eq. 8) of a join depends only on the two segments, never on the request,
so for each pair of pseudo-phoneme classes (previous, current) a :class:`JoinTable` holds, made
once per library and pair on first use, every ``C_cont(last_i, first_j)`` with, for each
current candidate ``j``, the previous candidates in ascending order of that cost. The first
:data:`HEAD` of every row are stored together, apart from the rest: they are summed without a
branch, and most candidates need nothing more, so a step reads one small block of memory
instead of the start of every long row.

A Viterbi step (:func:`best_predecessors`) is then additions and minima only. For candidate
``j`` it needs ``min_i c_i + w C_cont(i, j)`` (``w = 1 − γ``); walking ``j``'s predecessors from
the cheapest join, every predecessor not yet seen costs at least ``min_i c_i + w C_cont`` of the
current one, so the walk stops as soon as that bound exceeds the best sum found. The result is
the dense minimum over all pairs, the same value (the same additions) and the same index
(equal sums: the lower index, as ``np.argmin``), after looking at a few dozen pairs per
candidate instead of all of them (34 on average on the default library's silence →
fricative steps, of 719).

The walk is a loop, compiled by numba on first use (and cached on disk), as librosa does for
its own loops; :func:`step_loop` is the same loop uncompiled, for tests.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np

from synthesis.compiled import compiled

HEAD: Final[int] = 32
"""Predecessors per candidate stored in the head block of a :class:`JoinTable`."""

NO_LIMIT: Final[int] = np.iinfo(np.int64).max
"""The pair budget of a whole step."""


@dataclass(frozen=True, slots=True, eq=False)
class JoinTable:
    """The continuity costs from the candidates of one class to those of the next.

    Row ``j`` of ``head_order`` then ``tail_order`` lists the previous candidates by ascending
    join cost to current candidate ``j`` (ties: lower index first); ``head_costs`` then
    ``tail_costs`` hold those costs, ``C_cont = ‖last_i − first_j‖²`` (eq. 8).

    Attributes
    ----------
    head_order : np.ndarray [shape=(N_current, H), dtype=int32]
        The ``H = min(HEAD, N_previous)`` predecessors of cheapest join.
    head_costs : np.ndarray [shape=(N_current, H)]
    tail_order : np.ndarray [shape=(N_current, N_previous − H), dtype=int32]
        The others.
    tail_costs : np.ndarray [shape=(N_current, N_previous − H)]
    """

    head_order: np.ndarray
    head_costs: np.ndarray
    tail_order: np.ndarray
    tail_costs: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """``(N_current, N_previous)``."""
        rows, head = self.head_order.shape
        return int(rows), int(head + self.tail_order.shape[1])

    @property
    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(head_order, head_costs, tail_order, tail_costs)``, as :func:`step_loop` takes them."""
        return self.head_order, self.head_costs, self.tail_order, self.tail_costs

    def ranked(self) -> tuple[np.ndarray, np.ndarray]:
        """Whole rows: the predecessors [shape=(N_current, N_previous)] and their costs."""
        return (
            np.hstack([self.head_order, self.tail_order]),
            np.hstack([self.head_costs, self.tail_costs]),
        )


def join_costs(last: np.ndarray, first: np.ndarray) -> np.ndarray:
    """``‖last_i − first_j‖²`` for every pair [shape=(N_current, N_previous)].

    Parameters
    ----------
    last : np.ndarray [shape=(N_previous, 11)]
        Normalised last positions of the previous class's candidates.
    first : np.ndarray [shape=(N_current, 11)]
        Normalised first positions of the current class's candidates.
    """
    costs = np.zeros((first.shape[0], last.shape[0]))
    for channel in range(first.shape[1]):  # one channel at a time: no (N, N, 11) temporary
        difference = np.subtract.outer(first[:, channel], last[:, channel])
        difference *= difference
        costs += difference
    return costs


def join_table(last: np.ndarray, first: np.ndarray) -> JoinTable:
    """The :class:`JoinTable` from segments ending at ``last`` to segments starting at ``first``
    (arguments as for :func:`join_costs`)."""
    costs = join_costs(last, first)
    order = np.argsort(costs, axis=1, kind="stable").astype(np.int32)
    ranked = np.take_along_axis(costs, order, axis=1)
    head = min(HEAD, order.shape[1])
    parts = {
        "head_order": order[:, :head],
        "head_costs": ranked[:, :head],
        "tail_order": order[:, head:],
        "tail_costs": ranked[:, head:],
    }
    arrays = {name: np.ascontiguousarray(part) for name, part in parts.items()}
    for array in arrays.values():
        array.setflags(write=False)
    return JoinTable(**arrays)


def best_predecessors(
    table: JoinTable, cost: np.ndarray, weight: float, target: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """For each current candidate j: argmin_i and min_i of ``cost_i + weight · C_cont(i, j)``
    (plus ``target_j``).

    Parameters
    ----------
    table : JoinTable
    cost : np.ndarray [shape=(N_previous,)]
        Cheapest path cost ending in each previous candidate.
    weight : float
        ``1 − γ`` (0: no join cost, every candidate follows the cheapest predecessor).
    target : np.ndarray [shape=(N_current,)], optional
        Added to each minimum (the weighted duration costs of the current phoneme).

    Returns
    -------
    best : np.ndarray [shape=(N_current,)]
    value : np.ndarray [shape=(N_current,)]
    """
    n_current, _ = table.shape
    extra = np.zeros(n_current) if target is None else np.asarray(target, dtype=np.float64)
    if weight == 0.0:
        i = int(np.argmin(cost))
        return np.full(n_current, i), cost[i] + extra
    best = np.empty(n_current, dtype=np.int64)
    value = np.empty(n_current)
    fill_predecessors(table, cost, weight, extra, best, value)
    return best, value


def fill_predecessors(  # noqa: PLR0917 (the arrays of one step, in the order of the loop's)
    table: JoinTable,
    cost: np.ndarray,
    weight: float,
    target: np.ndarray,
    best: np.ndarray,
    value: np.ndarray,
    *,
    start: int = 0,
    budget: int | None = None,
) -> tuple[int, int]:
    """:func:`best_predecessors` (``weight > 0``) written into ``best`` and ``value``
    [shape=(N_current,)] for the candidates from ``start`` on, stopping after the candidate
    that brings the pairs looked at to ``budget`` (None: no limit), so a live stream can
    spread one step over frames. Returns the first candidate not done (N_current: all) and
    the pairs looked at."""
    limit = NO_LIMIT if budget is None else budget
    stop, looked = compiled(step_loop)(
        table.arrays, np.asarray(cost, np.float64), weight, target, best, value, start, limit
    )
    return stop, looked


def forward_steps(
    tables: Sequence[JoinTable],
    targets: Sequence[np.ndarray],
    cost: np.ndarray,
    weight: float,
    out: np.ndarray | None = None,
) -> tuple[list[np.ndarray], np.ndarray]:
    """Successive whole Viterbi steps, from the path costs ``cost`` of the phoneme before the
    first table: the best predecessors of every step and the path costs after the last.

    The offline pass: one compiled call a step and nothing else between them (a live stream
    spreads its steps with :func:`fill_predecessors` instead). With ``out`` [shape=(steps,
    ≥ N_current)], step i's predecessors are written into the start of row i (and returned
    as views of it).
    """
    backs: list[np.ndarray] = []
    loop, weight = compiled(step_loop), float(weight)
    cost = np.asarray(cost, np.float64)
    for i, (table, target) in enumerate(zip(tables, targets, strict=True)):
        rows = table.head_order.shape[0]
        best = np.empty(rows, dtype=np.int64) if out is None else out[i, :rows]
        if weight == 0.0:
            best[:], cost = best_predecessors(table, cost, weight, target)
        else:
            value = np.empty(rows)
            loop(table.arrays, cost, weight, target, best, value, 0, NO_LIMIT)
            cost = value
        backs.append(best)
    return backs, cost


def step_loop(  # noqa: PLR0917 (numba compiles positional parameters only)
    table: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    cost: np.ndarray,
    weight: float,
    target: np.ndarray,
    best: np.ndarray,
    value: np.ndarray,
    start: int,
    budget: int,
) -> tuple[int, int]:
    """The walk of :func:`best_predecessors` (``weight > 0``) for current candidates from
    ``start`` on, filling ``best`` and ``value``, until ``budget`` pairs have been looked at;
    returns the first candidate not done and the pairs looked at.

    ``table`` is ``(head_order, head_costs, tail_order, tail_costs)`` of a :class:`JoinTable`.
    Every pair of a row's head block is summed without a branch (the minimum, then the lowest
    index reaching it); the tail is walked only while the bound of its cheapest join can still
    reach that minimum: the head's last join is the tail's lower bound.
    """
    head_order, head_costs, tail_order, tail_costs = table
    floor = cost.min()
    width, tail_width = head_order.shape[1], tail_order.shape[1]
    totals = np.empty(width)
    looked = 0
    for j in range(start, head_order.shape[0]):
        if looked >= budget:
            return j, looked
        top = np.inf
        for r in range(width):
            total = cost[head_order[j, r]] + weight * head_costs[j, r]
            totals[r] = total
            top = min(top, total)
        arg = cost.size
        for r in range(width):
            if totals[r] == top:
                arg = min(arg, head_order[j, r])
        looked += width
        if tail_width and floor + weight * head_costs[j, width - 1] <= top:
            for r in range(tail_width):
                join = weight * tail_costs[j, r]
                if floor + join > top:  # no predecessor left can reach the best sum
                    break
                i = tail_order[j, r]
                total = cost[i] + join
                looked += 1
                if total < top or (total == top and i < arg):
                    top = total
                    arg = i
        best[j] = arg
        value[j] = top + target[j]
    return head_order.shape[0], looked
