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

from synthesis.errors import SynthesisError
from synthesis.headbrow.costs import check_gamma
from synthesis.headbrow.joins import best_predecessors, fill_predecessors
from synthesis.headbrow.library import SegmentLibrary
from synthesis.headbrow.select import DEFAULT_GAMMA, weighted_duration_costs
from synthesis.model import LaughRequest

ADVANCE_ROWS: Final[int] = 512
"""Candidates of the forward pass that one :meth:`OnlineSelection.advance` computes: a live
stream's frame does a bounded share of the largest steps (719 × 719 pairs on the default
library), and the pass still runs well ahead of the laugh (about 420 candidates a phoneme,
3.5 frames a phoneme at 25 fps); with half as many, steps forced by a late decision pile up
in single frames."""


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
        self._back: list[np.ndarray] = []
        self._ancestors = np.zeros((0, 0), dtype=np.int64)
        """Row s: the candidate of undecided phoneme ``n_decided + s`` that each candidate of
        the newest forward step descends from."""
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
        out = [int(v.indices[0]) if placeholder is None else placeholder for v in self._views]
        for k, local in enumerate(self._decided):
            out[k] = int(self._views[k].indices[local])
        return np.array(out, dtype=np.int64)

    def decide_all(self) -> None:
        """Decide every phoneme now, as the offline realizer does: the forward pass is run to
        the end without checking for merged survivors, then one backtrack commits the rest."""
        if self.method == "greedy":
            while len(self._decided) < len(self._views):
                self._decided.append(self._greedy_next())
            return
        while len(self._back) + 1 < len(self._views):
            self._forward()
        if len(self._decided) < len(self._views):
            self._backtrack(int(np.argmin(self._cost)), len(self._back))

    def advance(self) -> None:
        """Do a bounded share of work ahead of need: :data:`ADVANCE_ROWS` candidates of the
        forward pass, over one or several steps (a live stream calls this once per frame, so
        the forward pass is spread over the laugh instead of run in bursts)."""
        budget = ADVANCE_ROWS
        while self.method == "viterbi" and len(self._back) + 1 < len(self._views) and budget > 0:
            done, complete = self._forward(rows=budget)
            budget -= done
            if complete:
                self._commit_merged()

    def _decide_more(self) -> None:
        if self.method == "greedy":
            self._decided.append(self._greedy_next())
            return
        if len(self._back) + 1 == len(self._views):  # the forward pass is complete
            self._backtrack(int(np.argmin(self._cost)), len(self._back))
            return
        self._forward()
        self._commit_merged()

    def _greedy_next(self) -> int:
        k = len(self._decided)
        view = self._views[k]
        local = self._targets[k]
        if k > 0:
            previous = self._views[k - 1].last[self._decided[-1]]
            difference = view.first - previous
            local = local + (1.0 - self._gamma) * np.einsum("ij,ij->i", difference, difference)
        return int(np.argmin(local))

    def _forward(self, *, rows: int | None = None) -> tuple[int, bool]:
        """Compute the next forward step, or only ``rows`` more of its candidates.

        Returns the number of candidates computed and whether the step is complete.
        """
        k = len(self._back) + 1
        table = self._library.joins(self._labels[k - 1], self._labels[k])
        weight = 1.0 - self._gamma
        n = table.shape[0]
        if self._partial is None:
            if weight == 0.0 or (rows is not None and rows >= n):
                best, self._cost = best_predecessors(table, self._cost, weight, self._targets[k])
                return n, self._complete(best)
            self._partial = (np.empty(n, dtype=np.int64), np.empty(n), 0)
        best, value, done = self._partial
        stop = n if rows is None else min(n, done + rows)
        fill_predecessors(
            table, self._cost, weight, self._targets[k], best, value, rows=(done, stop)
        )
        if stop < n:
            self._partial = (best, value, stop)
            return stop - done, False
        self._partial, self._cost = None, value
        return stop - done, self._complete(best)

    def _complete(self, best: np.ndarray) -> bool:
        self._back.append(best)
        self.forward_steps += 1
        return True

    def _commit_merged(self) -> None:
        """Commit the steps where every survivor path of the newest step has merged.

        The ancestors of the newest step's candidates at each undecided step are carried
        forward one gather per step; a step is merged when its row holds one candidate, and
        then so is every earlier one.
        """
        back = self._back[-1]  # into step len(back) - 1, the newest step's predecessor
        rows = [self._ancestors[:, back]] if self._ancestors.shape[0] else []
        if len(self._back) - 1 >= len(self._decided):
            rows.append(back[None, :])
        if self._cost.size == 1:  # a single candidate: the newest step is decided too
            rows.append(np.zeros((1, 1), dtype=np.int64))
        self._ancestors = np.vstack(rows) if rows else np.zeros((0, back.size), np.int64)
        merged = np.flatnonzero(np.all(self._ancestors == self._ancestors[:, :1], axis=1))
        if merged.size:
            last = int(merged[-1]) + 1
            self._decided.extend(int(v) for v in self._ancestors[:last, 0])
            self._ancestors = self._ancestors[last:]

    def _backtrack(self, local: int, step: int) -> None:
        """Commit ``local`` at ``step`` and its ancestors down to the first undecided step."""
        path = [local]
        for k in range(step, len(self._decided), -1):
            path.append(int(self._back[k - 1][path[-1]]))
        self._decided.extend(reversed(path))
