"""The survivor walks of the online Viterbi (:mod:`synthesis.headbrow.online`), as loops.

A live stream commits phoneme k once every surviving path of the newest forward step runs
through one of its candidates. Finding the latest such step, and each newest candidate's
ancestor at a given step, are walks back through the best-predecessor rows; a few dozen array
operations each in NumPy, one compiled loop here (:func:`synthesis.compiled.compiled`).
"""

from __future__ import annotations

import numpy as np


def merge_loop(backs: np.ndarray, sizes: np.ndarray, newest: int, first: int) -> tuple[int, int]:
    """The latest step ``s`` (``first`` ≤ s ≤ ``newest``) where every path back from the
    candidates of step ``newest`` runs through one candidate, and that candidate;
    ``(-1, -1)`` if there is none. Row ``k − 1`` of ``backs`` holds the best predecessor of
    each candidate of step ``k``; ``sizes[k]`` is step k's number of candidates."""
    ancestors = np.arange(sizes[newest])
    step = newest
    while True:
        if ancestors.min() == ancestors.max():
            return int(ancestors[0]), step
        if step == first:
            return -1, -1
        for i in range(ancestors.shape[0]):
            ancestors[i] = backs[step - 1, ancestors[i]]
        step -= 1


def trace_loop(backs: np.ndarray, newest: int, step: int, out: np.ndarray) -> None:
    """For each candidate ``i`` of step ``newest``, its ancestor at ``step`` into ``out[i]``."""
    for i in range(out.shape[0]):
        ancestor = i
        for k in range(newest, step, -1):
            ancestor = backs[k - 1, ancestor]
        out[i] = ancestor
