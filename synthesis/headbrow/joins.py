"""Continuity costs between the segments of two classes, prepared once for the exact Viterbi.

The continuity cost (eq. 8) of a join depends only on the two segments, never on the request,
so for each pair of pseudo-phoneme classes (previous, current) a :class:`JoinTable` holds, made
once per library and pair on first use:

- ``costs``: every ``C_cont(last_i, first_j)`` [shape=(N_current, N_previous)];
- ``nearest`` / ``nearest_costs``: for each current candidate ``j``, the :data:`NEAREST`
  previous candidates of smallest join cost, ascending (ties: lower index first);
- ``beyond``: the next smallest join cost after them (every later one is at least this).

A Viterbi step (:func:`best_predecessors`) then needs only additions and minima. With
``v_i = c_{k−1}(i) / w`` (``w = 1 − γ``), candidate ``j`` needs ``min_i v_i + C_cont(i, j)``:

1. evaluate it over ``j``'s nearest predecessors and over the :data:`CHEAPEST` predecessors of
   smallest ``v`` (found per step by one partition);
2. every other predecessor has ``C_cont ≥ beyond_j`` and ``v ≥`` the next smallest ``v``, so
   their sum bounds all of them from below; where that bound cannot beat the minimum found,
   the minimum is exact;
3. the few candidates left open (about 1 % on the default library) take the minimum over all
   predecessors.

The result equals the dense minimum over all pairs (the bound of step 2 only skips pairs that
cannot reach it); it costs about (NEAREST + CHEAPEST) pairs per candidate instead of
N_previous.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np

NEAREST: Final[int] = 32
"""Nearest predecessors (by join cost) kept per candidate."""

CHEAPEST: Final[int] = 16
"""Predecessors of smallest path cost evaluated against every candidate at each step."""

_SLACK: Final[float] = 1e-9
"""Relative margin of the bound of step 2: a pair within it of the minimum is evaluated, so
rounding can never skip a pair that ties."""


@dataclass(frozen=True, slots=True, eq=False)
class JoinTable:
    """The continuity costs from the candidates of one class to those of the next.

    Attributes
    ----------
    costs : np.ndarray [shape=(N_current, N_previous)]
        ``C_cont(s_i, s_j) = ‖last_i − first_j‖²`` (eq. 8), row ``j``, column ``i``.
    nearest : np.ndarray [shape=(N_current, T)]
        For each current candidate, the ``T = min(NEAREST, N_previous)`` previous candidates
        of smallest join cost, ascending (ties: lower index first).
    nearest_costs : np.ndarray [shape=(N_current, T)]
        Their join costs.
    beyond : np.ndarray [shape=(N_current,)]
        The smallest join cost of a previous candidate not in ``nearest`` (inf if none).
    """

    costs: np.ndarray
    nearest: np.ndarray
    nearest_costs: np.ndarray
    beyond: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """``(N_current, N_previous)``."""
        rows, columns = self.costs.shape
        return int(rows), int(columns)


def join_table(last: np.ndarray, first: np.ndarray, *, nearest: int = NEAREST) -> JoinTable:
    """The :class:`JoinTable` from segments ending at ``last`` to segments starting at ``first``.

    Parameters
    ----------
    last : np.ndarray [shape=(N_previous, 11)]
        Normalised last positions of the previous class's candidates.
    first : np.ndarray [shape=(N_current, 11)]
        Normalised first positions of the current class's candidates.
    nearest : int
        How many nearest predecessors to keep per candidate (>= 1).
    """
    n_current, n_previous = first.shape[0], last.shape[0]
    costs = np.zeros((n_current, n_previous))
    for channel in range(first.shape[1]):  # one channel at a time: no (N, N, 11) temporary
        difference = np.subtract.outer(first[:, channel], last[:, channel])
        difference *= difference
        costs += difference
    kept = max(1, min(int(nearest), n_previous))
    if kept < n_previous:
        candidates = np.argpartition(costs, kept, axis=1)[:, : kept + 1]
    else:
        candidates = np.broadcast_to(np.arange(n_previous), costs.shape)
    values = np.take_along_axis(costs, candidates, axis=1)
    order = np.lexsort((candidates, values), axis=1)
    candidates = np.take_along_axis(candidates, order, axis=1)
    values = np.take_along_axis(values, order, axis=1)
    beyond = values[:, kept].copy() if kept < n_previous else np.full(n_current, np.inf)
    arrays = {
        "costs": costs,
        "nearest": np.ascontiguousarray(candidates[:, :kept], dtype=np.intp),
        "nearest_costs": np.ascontiguousarray(values[:, :kept]),
        "beyond": beyond,
    }
    for array in arrays.values():
        array.setflags(write=False)
    return JoinTable(**arrays)


def best_predecessors(
    table: JoinTable, cost: np.ndarray, weight: float, *, cheapest: int = CHEAPEST
) -> tuple[np.ndarray, np.ndarray]:
    """For each current candidate j: argmin_i and min_i of ``cost_i + weight · C_cont(i, j)``.

    Parameters
    ----------
    table : JoinTable
    cost : np.ndarray [shape=(N_previous,)]
        Cheapest path cost ending in each previous candidate.
    weight : float
        ``1 − γ`` (0: no join cost, every candidate follows the cheapest predecessor).
    cheapest : int
        How many predecessors of smallest cost to evaluate against every candidate (>= 1).

    Returns
    -------
    best : np.ndarray [shape=(N_current,)]
    value : np.ndarray [shape=(N_current,)]
    """
    n_current, n_previous = table.shape
    if weight == 0.0:
        i = int(np.argmin(cost))
        return np.full(n_current, i), np.full(n_current, cost[i])
    scaled = cost / weight
    rows = np.arange(n_current)
    near = scaled[table.nearest]
    near += table.nearest_costs
    # argmin then a pick: a minimum along short rows is several times slower in numpy
    picked = rows * near.shape[1] + near.argmin(axis=1)
    best = table.nearest.ravel()[picked]
    value = near.ravel()[picked]
    count = max(1, min(int(cheapest), n_previous))
    if count < n_previous:
        split = np.argpartition(scaled, count)
        chosen, floor = split[:count], float(scaled[split[count]])
    else:
        chosen, floor = np.arange(n_previous), np.inf
    through = table.costs[:, chosen]
    through += scaled[chosen]
    column = through.argmin(axis=1)
    other = through[rows, column]
    # Equal values: the lower index, as a dense argmin would choose.
    better = (other < value) | ((other == value) & (chosen[column] < best))
    best = np.where(better, chosen[column], best)
    value = np.where(better, other, value)
    bound = floor + table.beyond
    open_rows = np.flatnonzero(bound <= value + _SLACK * np.maximum(1.0, np.abs(value)))
    if open_rows.size:
        dense = table.costs[open_rows] + scaled
        columns = dense.argmin(axis=1)
        best[open_rows] = columns
        value[open_rows] = dense[np.arange(open_rows.size), columns]
    return best, value * weight
