"""PD gains of the torso and shoulder controllers and their exact discretisation.

Each controller is the paper's PD law acting on a unit inertia,
``α̈ = τ = k_p (target − α) − k_d α̇``: a second-order system with natural frequency
``ω = √k_p`` and damping ratio ``ζ = k_d / (2√k_p)``. With ``ζ ≥ 1`` its step response rises
monotonically to the target (no overshoot) and its impulse response is never negative, so a
target that stays on one side of 0 keeps the output on that side.

It is integrated exactly: the target is held over each frame (zero-order hold) and the state
advanced by the matrix exponential of the system over one frame (in closed form). The samples
are then exactly those of the continuous response, at every frame rate: no instability at
10 fps, no overshoot at 120 fps, the same motion at any rate.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Final

import numpy as np

from synthesis.errors import SynthesisError

TORSO_OMEGA: Final[float] = 2.0 * math.pi * 1.5
"""Torso natural frequency (rad/s): the spine follows head pitch with ~0.15 s of lag."""

SHOULDER_OMEGA: Final[float] = 2.0 * math.pi * 3.0
"""Shoulder natural frequency (rad/s): fast enough to shake with 4–5 calls per second."""


@dataclass(frozen=True, slots=True)
class PDGains:
    """Gains of the torso and shoulder PD controllers, and how far each follows the head.

    Attributes
    ----------
    torso_kp, torso_kd : float
        Torso PD gains (1/s², 1/s); default critically damped at 1.5 Hz.
    shoulder_kp, shoulder_kd : float
        Shoulder PD gains; default critically damped at 3 Hz.
    torso_share : float
        Total torso pitch (over vl2, vt10, vt6, vt3) per radian of head pitch.
    shoulder_gain : float
        Shoulder raise (rad) per rad/s of head pitch speed: each exhalation pulse of a laugh
        moves the head and shakes the shoulders up.
    noise_amplitude : float
        Peak of the Perlin sway on torso yaw and roll (rad, summed over the torso joints).
    noise_relative : float
        Perlin modulation of torso pitch, relative to the pitch (in [0, 1)).
    noise_frequency : float
        Lattice points of the Perlin noise per second (Hz).
    """

    torso_kp: float = TORSO_OMEGA**2
    torso_kd: float = 2.0 * TORSO_OMEGA
    shoulder_kp: float = SHOULDER_OMEGA**2
    shoulder_kd: float = 2.0 * SHOULDER_OMEGA
    torso_share: float = 0.35
    shoulder_gain: float = 0.08
    noise_amplitude: float = 0.02
    noise_relative: float = 0.3
    noise_frequency: float = 0.4

    def __post_init__(self) -> None:
        for item in fields(self):
            value = float(getattr(self, item.name))
            if not math.isfinite(value) or value < 0:
                raise SynthesisError(f"{item.name}={value!r} must be finite and >= 0")
            object.__setattr__(self, item.name, value)
        for name, kp, kd in (
            ("torso", self.torso_kp, self.torso_kd),
            ("shoulder", self.shoulder_kp, self.shoulder_kd),
        ):
            if kp <= 0:
                raise SynthesisError(f"{name}_kp={kp!r} must be > 0")
            if kd < 2.0 * math.sqrt(kp) * (1.0 - 1e-9):
                raise SynthesisError(
                    f"{name}_kd={kd!r} is under-damped (it would overshoot): it must be "
                    f">= 2 sqrt({name}_kp) = {2.0 * math.sqrt(kp):.6g}"
                )
        if self.noise_relative >= 1.0:
            raise SynthesisError(f"noise_relative={self.noise_relative!r} must be < 1")

    def to_arrays(self) -> dict[str, np.ndarray]:
        """One 0-d float array per gain (for the model bundle)."""
        return {name: np.array(value) for name, value in asdict(self).items()}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray]) -> PDGains:
        names = [item.name for item in fields(cls)]
        missing = [n for n in names if n not in arrays]
        if missing:
            raise SynthesisError(f"PD gains lack {missing}")
        try:
            values = {n: float(np.asarray(arrays[n]).reshape(())) for n in names}
        except (TypeError, ValueError):
            raise SynthesisError("PD gains must be single numbers") from None
        return cls(**values)


DEFAULT_GAINS: Final[PDGains] = PDGains()


@functools.lru_cache(maxsize=64)
def discretise(kp: float, kd: float, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact one-frame transition of ``α̈ = kp (u − α) − kd α̇`` with ``u`` held.

    With ``A = [[0, 1], [−kp, −kd]]``, σ = −kd/2 and μ = √(σ² − kp) (real for ζ ≥ 1),
    ``e^{A t} = e^{σt} [cosh(μt) I + sinh(μt)/μ (A − σI)]``; sinh(μt)/μ → t at critical
    damping is taken from its series there. A held target ``u`` is an equilibrium (u, 0), so
    the input gain is ``(I − e^{A t})`` applied to (1, 0).

    Returns
    -------
    transition : np.ndarray [shape=(2, 2)]
        Maps (α, α̇) at one frame to the next with u = 0.
    input_gain : np.ndarray [shape=(2,)]
        Added times ``u``.
    """
    dt = 1.0 / fps
    sigma = -0.5 * kd
    mu = math.sqrt(max(0.0, sigma * sigma - kp))
    x = mu * dt
    sinhc = 1.0 + x * x / 6.0 + x**4 / 120.0 if x < 1e-3 else math.sinh(x) / x
    decay = math.exp(sigma * dt)
    system = np.array([[0.0, 1.0], [-kp, -kd]])
    transition = decay * (math.cosh(x) * np.eye(2) + sinhc * dt * (system - sigma * np.eye(2)))
    gain = (np.eye(2) - transition)[:, 0]
    for array in (transition, gain):  # cached: shared by every controller of these gains
        array.setflags(write=False)
    return transition, gain
