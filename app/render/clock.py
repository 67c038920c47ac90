"""The one clock protocol: what a main loop asks for the time.

Implementations: :class:`AudioClock` (``laughlab play``: the position of the sound it plays),
:class:`WallClock` (no sound; the desktop's session time), :class:`SteppedClock` (a fixed step
per call, for tests) and the desktop's :class:`app.desktop.sound.PlaybackClock` (the position of
the sound the agent is making).
"""

from __future__ import annotations

import time
from typing import Protocol

import numpy as np


class Clock(Protocol):
    """Seconds since the performance started."""

    def now(self) -> float: ...


class SteppedClock:
    """Advances by ``step`` seconds each time it is asked (deterministic, for tests)."""

    def __init__(self, step: float) -> None:
        self.step = step
        self._calls = 0

    def now(self) -> float:
        value = self._calls * self.step
        self._calls += 1
        return value


class WallClock:
    """Monotonic time since creation, for animations without sound."""

    def __init__(self) -> None:
        self._start = time.perf_counter()

    def now(self) -> float:
        return time.perf_counter() - self._start


class AudioClock:
    """Plays mono ``samples`` on an :class:`~experiment.audio_io.AudioOutput`; the time is its
    playback position (:meth:`~experiment.audio_io.AudioOutput.position`, the desktop's too).

    The output's callback copies prepared samples only; the position is the stream's own clock
    since the sound's first sample reached the converter, so the face stays on the sound it
    hears. Before that, the time is 0.

    Raises
    ------
    ExperimentError
        No output device.
    """

    def __init__(
        self, samples: np.ndarray, sample_rate: int, *, device: str = "", latency: float = 0.3
    ) -> None:
        from experiment.audio_io import AudioOutput

        # Playing back, not answering: a deep buffer rides out a busy render loop (the
        # position is the converter's, so the face still follows what is heard).
        self._output = AudioOutput(device, sample_rate=sample_rate, latency=latency)
        self._output.play(np.asarray(samples, dtype=np.float32))

    def now(self) -> float:
        heard = self._output.position()
        return 0.0 if heard is None else heard

    def close(self) -> None:
        self._output.close()
