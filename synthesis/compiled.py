"""Loops compiled by numba on first use, with their plain Python form kept for tests.

A few inner loops (the Viterbi step, the greedy choice, the PD controllers) are recursions or
early-exit walks that array operations cannot express without doing far more work; they are
written as plain loops over floats and compiled, as librosa does for its own. Compilation
happens on first use and is cached on disk, so importing the package does not import numba.
No ``fastmath``: the compiled loop does the same IEEE operations in the same order as its
plain form, so both give the same bits.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any


@cache
def compiled(loop: Callable[..., Any]) -> Callable[..., Any]:
    """``loop`` compiled by numba, on first use (the machine code is cached on disk)."""
    import numba

    machine_code: Callable[..., Any] = numba.njit(cache=True, nogil=True)(loop)
    return machine_code
