"""Idle motion: blinks, breathing and small head movements, so the agent never freezes.

:class:`IdleMotion` is a pure function of time (for a given seed): the live render loop can ask
for any instant, in any order, and get the same pose an offline render gets.

- Blinks: spontaneous blink rate ≈ 17 per minute at rest (Bentivoglio et al. 1997); intervals
  drawn from a gamma distribution (shape 2.5, mean 3.5 s, at least 0.8 s); a blink closes in
  ≈ 80 ms and reopens in ≈ 170 ms.
- Breathing: ≈ 14 breaths per minute; the upper torso extends and the shoulders rise slightly
  on each inhalation.
- Head: a few slow sinusoids per axis (0.05–0.35 Hz, ≤ 1.5° in all), like a person at ease.
"""

from __future__ import annotations

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import channel_unit
from synthesis.model import Track, check_fps

IDLE_CHANNELS = (
    "close_t_l_eyelid",
    "close_t_r_eyelid",
    "close_b_l_eyelid",
    "close_b_r_eyelid",
    "head_pitch",
    "head_yaw",
    "head_roll",
    "vt3.pitch",
    "vt6.pitch",
    "l_sternoclavicular.roll",
    "r_sternoclavicular.roll",
)
BLINK_CLOSE_S = 0.08
BLINK_OPEN_S = 0.17
BLINK_MEAN_INTERVAL_S = 3.5
BLINK_MIN_INTERVAL_S = 0.8
BREATHS_PER_MINUTE = 14.0
BLOCK_S = 60.0
"""Blink times are drawn per block of this many seconds, each from its own seed."""


class IdleMotion:
    """Idle pose at any time: ``sample(times)`` → values [T, len(IDLE_CHANNELS)].

    Parameters
    ----------
    seed : int
        Different seeds give different (but equally natural) blinks and head motion.
    amplitude : float
        Scales breathing and head motion (0 turns them off; blinks stay).
    """

    channels = IDLE_CHANNELS

    def __init__(self, seed: int = 0, *, amplitude: float = 1.0) -> None:
        if amplitude < 0:
            raise SynthesisError(f"idle amplitude={amplitude!r} must be >= 0")
        self.seed = seed
        self.amplitude = amplitude
        rng = np.random.default_rng([seed, 0])
        self._head_freq = rng.uniform(0.05, 0.35, size=(3, 3))
        self._head_phase = rng.uniform(0, 2 * np.pi, size=(3, 3))
        self._head_amp = rng.uniform(0.002, 0.009, size=(3, 3)) * np.array([[1.0], [1.2], [0.6]])
        self._breath_phase = float(rng.uniform(0, 2 * np.pi))
        self._blocks: dict[int, np.ndarray] = {}

    def _blink_starts(self, block: int) -> np.ndarray:
        if block not in self._blocks:
            rng = np.random.default_rng([self.seed, 1, block])
            shape = 2.5
            gaps = rng.gamma(shape, (BLINK_MEAN_INTERVAL_S - BLINK_MIN_INTERVAL_S) / shape, 40)
            starts = block * BLOCK_S + np.cumsum(gaps + BLINK_MIN_INTERVAL_S) - gaps[0]
            self._blocks[block] = starts[starts < (block + 1) * BLOCK_S]
        return self._blocks[block]

    def blink(self, times: np.ndarray) -> np.ndarray:
        """Upper-eyelid closure in [0, 1] at ``times`` [shape=(T,)].

        Blinks are at least 0.8 s apart and last 0.25 s, so only the latest blink started
        before t can be under way at t.
        """
        blocks = np.unique(np.floor(times / BLOCK_S).astype(int))
        # A blink that starts at the end of the previous block can still be under way.
        needed = sorted({b for b in (*blocks.tolist(), *(blocks - 1).tolist()) if b >= 0})
        starts = np.concatenate([self._blink_starts(b) for b in needed] or [np.zeros(0)])
        latest = np.searchsorted(starts, times, side="right") - 1
        u = np.where(latest >= 0, times - starts[np.maximum(latest, 0)], np.inf)
        closing = np.clip(u / BLINK_CLOSE_S, 0.0, 1.0)
        opening = np.clip(1.0 - (u - BLINK_CLOSE_S) / BLINK_OPEN_S, 0.0, 1.0)
        closure = np.where(u < BLINK_CLOSE_S, closing, opening)
        return np.sin(0.5 * np.pi * closure) ** 2

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Idle channel values at ``times`` (s) [shape=(T, 11)]."""
        times = np.asarray(times, dtype=float)
        out = np.zeros((times.size, len(IDLE_CHANNELS)))
        closure = self.blink(times)
        out[:, 0:2] = 1024.0 * closure[:, None]
        out[:, 2:4] = 120.0 * closure[:, None]
        waves = np.sin(2 * np.pi * self._head_freq[None] * times[:, None, None] + self._head_phase)
        out[:, 4:7] = self.amplitude * np.sum(self._head_amp[None] * waves, axis=2)
        breath = np.sin(2 * np.pi * BREATHS_PER_MINUTE / 60.0 * times + self._breath_phase)
        out[:, 7] = -0.006 * self.amplitude * breath
        out[:, 8] = -0.004 * self.amplitude * breath
        out[:, 9:11] = 0.012 * self.amplitude * breath[:, None]
        return out

    def track(self, duration: float, *, fps: float, start: float = 0.0) -> Track:
        """Idle motion over ``[start, start + duration)`` as a track."""
        fps = check_fps(fps)
        if not duration > 0:
            raise SynthesisError(f"duration={duration!r} must be > 0")
        times = start + np.arange(round(duration * fps)) / fps
        units = [channel_unit(c) for c in IDLE_CHANNELS]
        return Track.from_names(fps, IDLE_CHANNELS, units, self.sample(times))
