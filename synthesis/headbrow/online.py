"""Segment choices made while a laugh plays, equal to the offline ones.

:class:`OnlineSelection` decides the segment of phoneme k as late as a live stream allows and as
early as exactness allows. For ``viterbi`` it runs the forward pass of the dynamic programme one
phoneme at a time and commits a decision as soon as every surviving path agrees on it (the
survivor paths of all candidates at the newest step share one ancestor): from then on no later
phoneme can change it, so the committed choices are exactly those of the offline
:func:`~synthesis.headbrow.select.select_segments`. The look-ahead this needs is the depth at
which survivors merge — usually a few phonemes; at worst the whole laugh. For ``greedy`` each
decision needs only the previous one, as in the paper's real-time system.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from synthesis.compiled import compiled
from synthesis.errors import SynthesisError
from synthesis.headbrow.costs import check_gamma
from synthesis.headbrow.joins import best_predecessors, fill_predecessors, forward_steps
from synthesis.headbrow.library import SegmentLibrary
from synthesis.headbrow.merges import merge_loop, trace_loop
from synthesis.headbrow.select import DEFAULT_GAMMA, greedy_choice, weighted_duration_costs
from synthesis.model import LaughRequest

ADVANCE_PAIRS: Final[int] = 8000
"""Pairs of the forward pass that one :meth:`OnlineSelection.advance` looks at (over one or
several steps): a live stream's frame does a bounded share (about 30 µs here) of even the
largest steps (silence → silence: about 52,000 pairs on the default library), and the pass
still runs ahead of the laugh (about 9,700 pairs a step on average, 3.6 frames a phoneme at
25 fps: about 2,700 pairs a frame needed)."""


class OnlineSelection:
    """Library segment indices of a request's phonemes, decided incrementally.

    Parameters
    ----------
    library : SegmentLibrary
    request : LaughRequest
    gamma : float
    method : {"viterbi", "greedy"}
    """

    def __init__(
        self,
        library: SegmentLibrary,
        request: LaughRequest,
        *,
        gamma: float = DEFAULT_GAMMA,
        method: str = "viterbi",
    ) -> None:
        if method not in ("viterbi", "greedy"):
            raise SynthesisError(f"online selection method {method!r} must be viterbi or greedy")
        self.method = method
        self._gamma = check_gamma(gamma)
        self._library = library
        self._labels = request.labels
        self._views = [library.view(label) for label in request.labels]
        self._durations = np.array([p.duration for p in request.phonemes])
        self._decided: list[int] = []
        self._chosen = np.array([v.indices[0] for v in self._views], dtype=np.int64)
        """Library index per phoneme: decided ones, then each class's first segment."""
        self._sizes = np.array([v.indices.size for v in self._views], dtype=np.int64)
        self._backs = np.empty((len(self._views), int(self._sizes.max())), dtype=np.int64)
        """Row k − 1: the best predecessor of each candidate of phoneme k (its first
        ``_sizes[k]`` entries), for the :attr:`forward_steps` steps done."""
        self._root: np.ndarray | None = None
        """For each candidate of the newest forward step, the candidate of the first undecided
        phoneme it descends from (None: to be traced again)."""
        self._root_merged = False
        """Whether :attr:`_root` holds one candidate only (kept as it changes)."""
        self._targets = weighted_duration_costs(self._views, self._durations, self._gamma)
        self._partial: tuple[np.ndarray, np.ndarray, int] | None = None
        """The step being computed over several :meth:`advance` calls: best, value, rows done."""
        self._cost = self._targets[0]
        self.forward_steps = 0
        """Forward steps of the dynamic programme run so far (the work done)."""

    @property
    def n_decided(self) -> int:
        return len(self._decided)

    def index(self, k: int) -> int:
        """The library index of phoneme ``k``'s segment (decides up to k if needed)."""
        if not 0 <= k < len(self._views):
            raise SynthesisError(f"phoneme {k} is outside the request (0..{len(self._views) - 1})")
        while len(self._decided) <= k:
            self._decide_more()
        return int(self._views[k].indices[self._decided[k]])

    def indices(self, *, placeholder: int | None = None) -> np.ndarray:
        """Decided indices, then ``placeholder`` (default: each class's first segment)."""
        out = self._chosen.copy()
        if placeholder is not None:
            out[len(self._decided) :] = placeholder
        return out

    def decide_all(self) -> None:
        """Decide every phoneme now, as the offline realizer does: the forward pass is run to
        the end without checking for merged survivors, then one backtrack commits the rest."""
        if self.method == "greedy":
            while len(self._decided) < len(self._views):
                self._commit([self._greedy_next()])
            return
        if self._partial is not None:  # finish the step in progress
            self._forward()
        first = self.forward_steps + 1
        labels, tables = self._labels, self._library.joins
        backs, self._cost = forward_steps(
            [tables(labels[k - 1], labels[k]) for k in range(first, len(labels))],
            self._targets[first:],
            self._cost,
            1.0 - self._gamma,
            out=self._backs[first - 1 :],
        )
        self.forward_steps += len(backs)
        if len(self._decided) < len(self._views):
            self._backtrack(int(np.argmin(self._cost)), self.forward_steps)

    def advance(self) -> None:
        """Do a bounded share of work ahead of need: about :data:`ADVANCE_PAIRS` pairs of the
        forward pass, over one or several steps (a live stream calls this once per frame, so
        the forward pass is spread over the laugh instead of run in bursts)."""
        if self.method != "viterbi" or len(self._decided) == len(self._views):
            return
        if self.forward_steps + 1 == len(self._views):  # the pass is complete: commit the rest
            self._backtrack(int(np.argmin(self._cost)), self.forward_steps)
            return
        if self._merged():  # committing is this call's share
            self._commit_merged()
            return
        budget = ADVANCE_PAIRS
        while self.forward_steps + 1 < len(self._views) and budget > 0:
            looked, complete = self._forward(pairs=budget)
            budget -= looked
            if complete:
                self._update_root()

    def _decide_more(self) -> None:
        if self.method == "greedy":
            self._commit([self._greedy_next()])
            return
        if self.forward_steps + 1 == len(self._views):  # the forward pass is complete
            self._backtrack(int(np.argmin(self._cost)), self.forward_steps)
        else:
            self._forward()
            self._update_root()
            self._commit_merged()

    def _greedy_next(self) -> int:
        k = len(self._decided)
        previous = self._views[k - 1].last[self._decided[-1]] if k else None
        return greedy_choice(self._views[k], self._targets[k], previous, 1.0 - self._gamma)

    def _forward(self, *, pairs: int | None = None) -> tuple[int, bool]:
        """Compute the next forward step, or only its candidates up to about ``pairs`` pairs.

        Returns the pairs looked at and whether the step is complete.
        """
        k = self.forward_steps + 1
        table = self._library.joins(self._labels[k - 1], self._labels[k])
        weight = 1.0 - self._gamma
        n = table.shape[0]
        if weight == 0.0:
            self._backs[k - 1, :n], self._cost = best_predecessors(
                table, self._cost, weight, self._targets[k]
            )
            return n, self._complete()
        if self._partial is None:
            self._partial = (self._backs[k - 1, :n], np.empty(n), 0)
        best, value, start = self._partial
        stop, looked = fill_predecessors(
            table, self._cost, weight, self._targets[k], best, value, start=start, budget=pairs
        )
        if stop < n:
            self._partial = (best, value, stop)
            return looked, False
        self._partial, self._cost = None, value
        return looked, self._complete()

    def _complete(self) -> bool:
        self.forward_steps += 1
        return True

    def _update_root(self) -> None:
        """After a completed step, carry each newest candidate's ancestor at the first
        undecided phoneme forward (one gather), or trace it anew."""
        newest, first = self.forward_steps, len(self._decided)
        if self._root is None or first == newest:
            self._set_root(self._trace(first))
        else:
            self._set_root(self._root[self._backs[newest - 1, : self._sizes[newest]]])

    def _merged(self) -> bool:
        """Whether every survivor path of the newest step runs through one candidate of the
        first undecided phoneme: then no later phoneme can change its choice."""
        return self._root_merged

    def _set_root(self, root: np.ndarray | None) -> None:
        self._root = root
        self._root_merged = root is not None and bool(root.min() == root.max())

    def _commit_merged(self) -> None:
        """Commit every phoneme up to the latest step where the survivor paths of the newest
        step have merged (the survivors traced back from the newest step), if any."""
        if not self._merged():
            return
        local, step = compiled(merge_loop)(
            self._backs, self._sizes, self.forward_steps, len(self._decided)
        )
        self._backtrack(local, step)

    def _trace(self, step: int) -> np.ndarray:
        """For each candidate of the newest step, its ancestor at ``step``."""
        newest = self.forward_steps
        ancestors = np.empty(self._sizes[newest], dtype=np.int64)
        compiled(trace_loop)(self._backs, newest, step, ancestors)
        return ancestors

    def _backtrack(self, local: int, step: int) -> None:
        """Commit ``local`` at ``step`` and its ancestors down to the first undecided step."""
        path = [local]
        for k in range(step, len(self._decided), -1):
            path.append(int(self._backs[k - 1, path[-1]]))
        self._commit(path[::-1])
        newest = self.forward_steps  # the newest candidates' ancestors at the next undecided one
        self._set_root(None if len(self._decided) > newest else self._trace(len(self._decided)))

    def _commit(self, locals_: list[int]) -> None:
        """Decide the next phonemes: candidates ``locals_`` of their classes."""
        for local in locals_:
            k = len(self._decided)
            self._decided.append(local)
            self._chosen[k] = self._views[k].indices[local]
