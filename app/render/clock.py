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
    """Plays mono ``samples`` through sounddevice; the time is the playback position.

    The output stream's callback copies prepared samples only (no allocation beyond the
    block), and counts frames handed to the device; ``now`` converts that count, minus the
    device's reported output latency, to seconds, so the face stays on the sound it hears.
    """

    def __init__(self, samples: np.ndarray, sample_rate: int) -> None:
        import sounddevice as sd

        self._samples = np.asarray(samples, dtype=np.float32)
        self._rate = sample_rate
        self._position = 0
        self._stream = sd.OutputStream(
            samplerate=sample_rate, channels=1, dtype="float32", callback=self._fill
        )
        self._latency = float(self._stream.latency)
        self._stream.start()

    def _fill(self, out: np.ndarray, frames: int, _time: object, _status: object) -> None:
        chunk = self._samples[self._position : self._position + frames]
        out[: len(chunk), 0] = chunk
        out[len(chunk) :, 0] = 0.0
        self._position += frames

    def now(self) -> float:
        return max(self._position / self._rate - self._latency, 0.0)

    def close(self) -> None:
        self._stream.stop()
        self._stream.close()
