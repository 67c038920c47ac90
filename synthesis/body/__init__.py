"""Torso and shoulder motion by PD control from the head pitch, with Perlin noise (section 4.3).

Public API: torso_and_shoulders, BodyController, PDGains, DEFAULT_GAINS, TORSO_WEIGHTS,
CLAVICLE_WEIGHTS, PerlinNoise1D, perlin_1d.
"""

from synthesis.body.controller import (
    CLAVICLE_WEIGHTS,
    TORSO_WEIGHTS,
    BodyController,
    torso_and_shoulders,
)
from synthesis.body.gains import DEFAULT_GAINS, PDGains
from synthesis.body.noise import PerlinNoise1D, perlin_1d

__all__ = [
    "CLAVICLE_WEIGHTS",
    "DEFAULT_GAINS",
    "TORSO_WEIGHTS",
    "BodyController",
    "PDGains",
    "PerlinNoise1D",
    "perlin_1d",
    "torso_and_shoulders",
]
