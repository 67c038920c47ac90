"""How fast the laughter voice renders, for ``laughlab bench`` and the corpus simulator's budget."""

from __future__ import annotations

import math
import time

from synthesis.errors import SynthesisError
from synthesis.model import LaughRequest, Phoneme
from synthesis.voice.render import synthesize_laugh


def typical_laugh(*, bouts: int = 1, intensity: float = 0.8) -> LaughRequest:
    """An inhalation onset, six /h/-a calls with pauses, a final inhalation; ``bouts`` times.

    Returns
    -------
    LaughRequest
        About 2.1 s per bout, without prosody.
    """
    call = (Phoneme("fricative", 0.06), Phoneme("a", 0.12), Phoneme("silence", 0.05))
    bout = (Phoneme("fricative", 0.3), *call * 6, Phoneme("fricative", 0.4))
    return LaughRequest(bout * bouts, intensity=intensity)


def measure_speed(*, sample_rate: int = 16000, seconds: float = 20.0, repeats: int = 3) -> float:
    """Seconds of audio rendered per second of computation (best of ``repeats``).

    Parameters
    ----------
    sample_rate : int
    seconds : float
        Length of the laugh to render (repeated bouts of :func:`typical_laugh`).
    repeats : int

    Returns
    -------
    float
        The real-time factor: 100 means one second of laughter takes 10 ms.
    """
    if not (math.isfinite(seconds) and 0 < seconds <= 600):
        raise SynthesisError(f"seconds={seconds!r} must be in (0, 600]")
    if repeats < 1:
        raise SynthesisError(f"repeats={repeats!r} must be >= 1")
    one_bout = typical_laugh().duration
    request = typical_laugh(bouts=max(1, round(seconds / one_bout)))
    best = math.inf
    for _ in range(repeats):
        started = time.perf_counter()
        synthesize_laugh(request, sample_rate=sample_rate)
        best = min(best, time.perf_counter() - started)
    return request.duration / best
