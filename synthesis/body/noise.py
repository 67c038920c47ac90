"""One-dimensional gradient (Perlin) noise, seeded, for the torso's idle sway."""

from __future__ import annotations

import functools
from typing import Final

import numpy as np

LATTICE: Final[int] = 256
"""Lattice period: the noise repeats every 256 units (about 11 minutes at the default 0.4 Hz)."""


class PerlinNoise1D:
    """Classic 1-D gradient noise (Perlin 1985, with the quintic fade of Perlin 2002).

    At each integer lattice point ``i`` a gradient ``g_i`` in [-1, 1] is drawn from ``seed``
    (through a shuffled permutation, as Perlin's hash does); between lattice points the two
    linear ramps ``g_i (x − i)`` and ``g_{i+1} (x − i − 1)`` are blended by
    ``6t⁵ − 15t⁴ + 10t³``. The result is continuous with continuous first and second
    derivatives, 0 at lattice points, and scaled by 2 so that it lies in [-1, 1].
    """

    __slots__ = ("_gradients",)

    def __init__(self, seed: int | tuple[int, ...] = 0) -> None:
        self._gradients = _gradients(seed)

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        """Noise at positions ``x`` (any shape), in [-1, 1]."""
        position = np.asarray(x, dtype=np.float64)
        floor = np.floor(position)
        t = position - floor
        lattice = floor.astype(np.int64) & (LATTICE - 1)
        g0 = self._gradients[lattice]
        g1 = self._gradients[(lattice + 1) & (LATTICE - 1)]
        near = g0 * t
        far = g1 * (t - 1.0)
        fade = t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
        return 2.0 * (near + fade * (far - near))


@functools.lru_cache(maxsize=256)
def _gradients(seed: int | tuple[int, ...]) -> np.ndarray:
    """The shuffled lattice gradients of ``seed`` (read-only: made once per seed, as every
    laugh's body controller asks for the same few)."""
    generator = np.random.default_rng(seed)
    permutation = generator.permutation(LATTICE)
    gradients = generator.uniform(-1.0, 1.0, size=LATTICE)[permutation]
    gradients.setflags(write=False)
    return gradients


def perlin_1d(x: np.ndarray | float, *, seed: int | tuple[int, ...] = 0) -> np.ndarray:
    """1-D Perlin noise of ``x`` [same shape] in [-1, 1], the same for the same ``seed``."""
    return PerlinNoise1D(seed)(x)
