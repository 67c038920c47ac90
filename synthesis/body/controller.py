"""Torso and shoulder motion driven by the synthesized head pitch (the paper, section 4.3).

Two PD controllers (:mod:`synthesis.body.gains`) follow targets set by the head pitch ``h``:

- torso: target ``torso_share · h``, the total forward bend of the spine, shared out as
  vt3 40 %, vt6 30 %, vt10 20 %, vl2 10 % (the upper spine moves most, as in a laughing bow);
- shoulders: target ``shoulder_gain · |ḣ|`` (ḣ by backward difference): each exhalation
  pulse moves the head and shakes both shoulders up; the raise (clavicle roll) goes 60 % to
  the sternoclavicular and 40 % to the acromioclavicular joints.

Perlin noise (:mod:`synthesis.body.noise`) moves the torso on its three axes: yaw and roll sway
by up to ``noise_amplitude``; pitch is modulated by ``1 + noise_relative · n(t)`` rather than
offset, so the torso never bends against the head (the paper found no case of torso and head
going opposite ways).

The neck ``vc4`` takes the opposite of the total torso rotation and ``skullbase`` stays 0: a
renderer that composes the chain spine → vc4 → skullbase and applies ``head_pitch/yaw/roll``
at the skull base shows the head at the rotation the corpus measured (relative to the room,
not to the bending chest). The arm joints ``l/r_shoulder`` are not driven (0).
"""

from __future__ import annotations

from typing import Final

import numpy as np

from synthesis.body.gains import DEFAULT_GAINS, PDGains, discretise
from synthesis.body.noise import PerlinNoise1D
from synthesis.compiled import compiled
from synthesis.errors import SynthesisError
from synthesis.faps import AXES, BODY_JOINTS, body_channels
from synthesis.model import Track, check_fps

TORSO_WEIGHTS: Final[dict[str, float]] = {"vt3": 0.4, "vt6": 0.3, "vt10": 0.2, "vl2": 0.1}
CLAVICLE_WEIGHTS: Final[dict[str, float]] = {
    "l_sternoclavicular": 0.6,
    "r_sternoclavicular": 0.6,
    "l_acromioclavicular": 0.4,
    "r_acromioclavicular": 0.4,
}
BODY_CHANNELS: Final[tuple[str, ...]] = body_channels()
_NOISE_BLOCK: Final[int] = 256
"""Frames of noise the live controller prepares at once."""


def _column(joint: str, axis: str) -> int:
    return BODY_JOINTS.index(joint) * len(AXES) + AXES.index(axis)


def _pd_row(kp: float, kd: float, fps: float) -> list[float]:
    """One PD controller's row of the state :func:`follow_loop` takes, at rest at 0."""
    transition, gain = discretise(kp, kd, fps)
    return [*transition.ravel().tolist(), *gain[:2].tolist(), 0.0, 0.0]


def follow_loop(  # noqa: PLR0917 (numba compiles positional parameters only)
    head: np.ndarray,
    previous: float,
    fps: float,
    shares: tuple[float, float],
    torso: np.ndarray,
    shoulder: np.ndarray,
    state: np.ndarray,
) -> float:
    """Both PD controllers over ``head`` (pitch per frame): torso positions into ``torso``,
    shoulder positions into ``shoulder``; returns the last head pitch.

    ``state`` [shape=(2, 8)] holds per controller (torso, shoulder) ``a11 a12 a21 a22 b1 b2``
    then position and velocity, updated in place. ``shares`` is ``(torso_share,
    shoulder_gain)``. Compiled by numba (:func:`synthesis.compiled.compiled`); this plain form
    gives the same bits.
    """
    torso_share, shoulder_gain = shares
    for i in range(head.shape[0]):
        value = head[i]
        speed = abs((value - previous) * fps)
        previous = value
        c, target = state[0], torso_share * value
        position = c[0] * c[6] + c[1] * c[7] + c[4] * target
        c[7] = c[2] * c[6] + c[3] * c[7] + c[5] * target
        c[6] = position
        torso[i] = position
        c, target = state[1], shoulder_gain * speed
        position = c[0] * c[6] + c[1] * c[7] + c[4] * target
        c[7] = c[2] * c[6] + c[3] * c[7] + c[5] * target
        c[6] = position
        shoulder[i] = position
    return previous


def _noise(generators: list[PerlinNoise1D], times: np.ndarray, frequency: float) -> np.ndarray:
    """Perlin noise per torso axis (pitch, yaw, roll) at ``times`` [shape=(T, 3)]."""
    return np.column_stack([g(times * frequency) for g in generators])


def _mixing() -> np.ndarray:
    """Maps (torso pitch, yaw, roll, shoulder raise) to the 36 body channels [shape=(4, 36)].

    Each channel gets one weighted term, so the product is exact whatever the BLAS does.
    """
    mixing = np.zeros((len(AXES) + 1, len(BODY_CHANNELS)))
    for row, axis in enumerate(AXES):
        for joint, weight in TORSO_WEIGHTS.items():
            mixing[row, _column(joint, axis)] = weight
        mixing[row, _column("vc4", axis)] = -1.0
    for joint, weight in CLAVICLE_WEIGHTS.items():
        mixing[len(AXES), _column(joint, "roll")] = weight
    return mixing


_MIXING: Final[np.ndarray] = _mixing()


def _assemble(
    torso: np.ndarray, shoulder: np.ndarray, noise: np.ndarray, gains: PDGains
) -> np.ndarray:
    """Body channel values [shape=(T, 36)] from the controller outputs [shape=(T,)]."""
    rotation = np.column_stack(
        [
            torso * (1.0 + gains.noise_relative * noise[:, 0]),
            gains.noise_amplitude * noise[:, 1],
            gains.noise_amplitude * noise[:, 2],
            shoulder,
        ]
    )
    return rotation @ _MIXING


class BodyController:
    """Torso and shoulders frame by frame (live) or block by block: one head pitch per frame in,
    one body frame out. :func:`torso_and_shoulders` is this controller run over a whole laugh, so
    the live and the offline motion are the same computation.
    """

    __slots__ = ("_block", "_block_start", "_frame", "_generators", "_previous", "_shares",
                 "_state", "fps", "gains")  # fmt: skip

    def __init__(
        self, *, fps: float, gains: PDGains = DEFAULT_GAINS, seed: int = 0, frames: int = 0
    ) -> None:
        self.fps = check_fps(fps)
        self.gains = gains
        self._generators = [PerlinNoise1D((seed, axis)) for axis in range(len(AXES))]
        self._state = np.array(
            [
                _pd_row(gains.torso_kp, gains.torso_kd, self.fps),
                _pd_row(gains.shoulder_kp, gains.shoulder_kd, self.fps),
            ]
        )
        """Torso then shoulder controller: transition, input gain, position, velocity."""
        self._shares = (float(gains.torso_share), float(gains.shoulder_gain))
        self._previous: float | None = None
        self._frame = 0
        self._block = np.zeros((0, len(AXES)))
        self._block_start = 0
        if frames > 0:  # a laugh of known length: its noise now, so no later step makes any
            self._block = _noise(
                self._generators, np.arange(frames) / self.fps, gains.noise_frequency
            )

    @property
    def frame(self) -> int:
        """Frames emitted so far."""
        return self._frame

    def step(self, head_pitch_value: float) -> np.ndarray:
        """The body channels [shape=(36,)] for the next frame, given its head pitch (rad)."""
        return self.steps(np.array([head_pitch_value], dtype=np.float64))[0]

    def steps(self, head_pitch: np.ndarray) -> np.ndarray:
        """The body channels [shape=(T, 36)] of the next T frames, given their head pitch."""
        head = np.asarray(head_pitch, dtype=np.float64)
        if head.ndim != 1:
            raise SynthesisError(f"head pitch must be a finite 1-D array, got shape {head.shape}")
        if head.size == 0:
            return np.zeros((0, len(BODY_CHANNELS)))
        if not np.isfinite(head).all():
            bad = int(np.flatnonzero(~np.isfinite(head))[0])
            frame = self._frame + bad
            raise SynthesisError(
                f"head pitch must be a finite 1-D array ({float(head[bad])!r} at frame {frame})"
            )
        gains = self.gains
        if self._previous is None:
            self._state[0, 6] = self._shares[0] * float(head[0])
            self._previous = float(head[0])
        torso, shoulder = np.empty(head.size), np.empty(head.size)
        self._previous = compiled(follow_loop)(
            head, self._previous, float(self.fps), self._shares, torso, shoulder, self._state
        )
        noise = self._noise_rows(head.size)
        return _assemble(torso, shoulder, noise, gains)

    def _noise_rows(self, count: int) -> np.ndarray:
        """Noise of the next ``count`` frames, from a block prepared ahead for live steps."""
        offset = self._frame - self._block_start
        if offset + count > len(self._block):
            self._block_start, offset = self._frame, 0
            frames = np.arange(self._frame, self._frame + max(count, _NOISE_BLOCK))
            self._block = _noise(self._generators, frames / self.fps, self.gains.noise_frequency)
        self._frame += count
        return self._block[offset : offset + count]


def torso_and_shoulders(
    head_pitch: np.ndarray, *, fps: float, gains: PDGains = DEFAULT_GAINS, seed: int = 0
) -> Track:
    """Torso and shoulder joint rotations following ``head_pitch`` (see the module notes).

    Parameters
    ----------
    head_pitch : np.ndarray [shape=(T,)]
        Head pitch per frame (rad, positive = nod down).
    fps : float
    gains : PDGains
    seed : int
        Seeds the Perlin noise.

    Returns
    -------
    Track
        ``synthesis.faps.body_channels()`` (36, rad) [shape=(T, 36)].
    """
    controller = BodyController(fps=fps, gains=gains, seed=seed)
    values = controller.steps(head_pitch)
    return Track.from_names(controller.fps, BODY_CHANNELS, ["rad"] * len(BODY_CHANNELS), values)
