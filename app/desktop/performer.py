"""The live agent: idle motion at all times, plus what it is performing now.

A :class:`Cue` is what the agent plays on a signal of the session (speech with lip sync, a
smile, a laugh), prepared beforehand as one matrix of channel values and its sound. During the
session :class:`LiveAgent` adds the current cue's frame at its playback time to the idle motion
of the session time and turns the sum into a pose: the agent never freezes, between events or
during them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import Pose, pose_from_values
from synthesis.idle import IdleMotion
from synthesis.layers import ChannelLayout


@dataclass(frozen=True, slots=True)
class Cue:
    """Motion (channel values at ``fps``) and the sound that goes with it.

    Parameters
    ----------
    names : tuple of str [shape=(C,)]
        Channel names (:mod:`synthesis.faps` conventions).
    values : np.ndarray [shape=(T, C)]
        Frame ``i`` shows time ``i / fps`` of the sound.
    fps : float
    sound : np.ndarray [shape=(n,)] or None
        Mono float samples at ``sample_rate``; None for a silent cue.
    sample_rate : int
    """

    names: tuple[str, ...]
    values: np.ndarray = field(repr=False)
    fps: float
    sound: np.ndarray | None = field(default=None, repr=False)
    sample_rate: int = 48000

    @property
    def duration(self) -> float:
        """Seconds until both the motion and the sound have ended."""
        motion = len(self.values) / self.fps
        heard = 0.0 if self.sound is None else len(self.sound) / self.sample_rate
        return max(motion, heard)

    def row(self, seconds: float) -> np.ndarray:
        """Channel values shown at ``seconds`` [shape=(C,)]; zeros after the motion ends."""
        frame = int(np.floor(seconds * self.fps + 1e-9))
        if frame < 0 or frame >= len(self.values):
            return np.zeros(len(self.names))
        return self.values[frame]


class LiveAgent:
    """Idle motion plus the current cue, as a pose for any instant.

    Parameters
    ----------
    model : AgentModel
    seed : int
        Seed of the idle motion (blinks, breathing, head).
    """

    def __init__(self, model: AgentModel, *, seed: int = 0) -> None:
        self.model = model
        self.idle = IdleMotion(seed)
        self.cue: Cue | None = None
        self._layout = ChannelLayout.of([self.idle.channels])

    def start(self, cue: Cue | None) -> None:
        """Perform ``performance`` from its time 0 on (None: idle only)."""
        self.cue = cue
        layers = [self.idle.channels] + ([] if cue is None else [cue.names])
        self._layout = ChannelLayout.of(layers)

    def values(self, session_s: float, performance_s: float) -> dict[str, float]:
        """Channel values at session time ``session_s``, ``performance_s`` into the cue.

        Combined as the realizer combines its layers: values add up, eyelid closures take the
        maximum (a blink during a laugh's half-closed eyes shuts them, no further).
        """
        layers = [self.idle.sample(np.array([session_s]))]
        if self.cue is not None:
            layers.append(self.cue.row(performance_s)[None, :])
        row = self._layout.apply(layers)[0]
        return dict(zip(self._layout.names, row.tolist(), strict=True))

    def pose(self, session_s: float, performance_s: float) -> Pose:
        return pose_from_values(self.model, self.values(session_s, performance_s))
