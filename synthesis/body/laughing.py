"""The laughing body the corpus cannot hold, laid over the PD controllers' motion.

The corpus' head pitch moves by a few degrees, and the torso and shoulders that follow it
(:mod:`synthesis.body.controller`) by less: true to the recordings, but too small to see on a
screen at 60–80 cm. What laughter shows of the body (``research/laughter.md``; Ruch & Ekman
2001) is added here, as pure functions of the request and time (so a live frame and an offline
one are the same):

- the head tilts back at the onset of a strong laugh and comes back over the bout, bobs back
  with each call and bows forward at the end (:func:`head_lift`); the realizer feeds this to
  the PD controllers with the synthesized head pitch, scaled by :data:`PD_DISPLAY_GAIN`, so
  the torso leans back then forward with the head (never against it) and the shoulders shake
  with each call's head motion, as the paper's model has it, at a size a participant sees;
- the shoulders rise with each call's exhalation pulse;
- an inhalation opens the laugh and another closes it: the chest lifts (the spine extends),
  the head lifts a little and the shoulders rise.

The neck (``vc4``) takes back the torso's added pitch, as in the controller, so the head keeps
the pitch of ``head_pitch``.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from synthesis.body.controller import CLAVICLE_WEIGHTS, TORSO_WEIGHTS
from synthesis.layers import call_pulses, envelope
from synthesis.model import LaughRequest

HEAD_ONSET_TILT: Final[float] = 0.16
"""Backward head tilt (rad) at the onset of a laugh of intensity 1."""
TILT_RISE_S: Final[float] = 0.45
"""How long the head takes to tilt back at the onset (s): slow enough for the torso to follow."""
HEAD_CALL_BOB: Final[float] = 0.03
"""Backward head bob (rad) on each call of a laugh of intensity 1."""
HEAD_BOW: Final[float] = 0.14
"""Forward head bow (rad) at the end of a laugh of intensity 1: the laugh's last part bends
forward, the torso with it."""
PD_DISPLAY_GAIN: Final[float] = 2.0
"""The PD controllers follow the shown head pitch times this: the torso leans twice the
corpus' share with the head, the shoulders shake twice as far with its motion (at the
corpus' scale a participant at 60–80 cm from the screen would not see either)."""
STRONG_FROM: Final[float] = 0.4
"""Intensity from which the head tilts back at the onset (growing to its full tilt at 1)."""
SHOULDER_SHAKE: Final[float] = 0.14
"""Shoulder raise (rad of clavicle roll) on each call of a laugh of intensity 1."""
INHALE_LIFT, INHALE_HEAD, INHALE_SHOULDERS = 0.03, 0.03, 0.04
"""Spine extension, head lift and shoulder raise (rad) of an inhalation."""
INHALE_S: Final[float] = 0.4
"""How long each inhalation lasts (s)."""

LAUGHING_BODY_CHANNELS: Final[tuple[str, ...]] = (
    "head_pitch",
    *(f"{joint}.pitch" for joint in TORSO_WEIGHTS),
    "vc4.pitch",
    *(f"{joint}.roll" for joint in CLAVICLE_WEIGHTS),
)
"""Channels of :func:`laughing_body`."""


def _strength(intensity: float) -> float:
    t = float(np.clip((intensity - STRONG_FROM) / (1.0 - STRONG_FROM), 0.0, 1.0))
    return t * t * (3.0 - 2.0 * t)


def _bump(times: np.ndarray, start: float, length: float) -> np.ndarray:
    """A raised-cosine bump over [start, start + length] [shape=(T,)]."""
    phase = np.clip((times - start) / length, 0.0, 1.0)
    return np.sin(np.pi * phase) ** 2


def _inhalations(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """The opening and the closing inhalation, each a bump of :data:`INHALE_S` [shape=(T,)]."""
    length = min(INHALE_S, 0.5 * request.duration)
    return _bump(times, 0.0, length) + _bump(times, request.duration - length, length)


def _sway(request: LaughRequest, times: np.ndarray, on: np.ndarray) -> np.ndarray:
    """The slow part of the head's lift [shape=(T,)]: back at the onset of a strong laugh,
    easing off over the bout (the tilt of a laugh's first burst), forward at the end."""
    duration = max(request.duration, 1e-6)
    progress = np.clip(times / duration, 0.0, 1.0)
    rise = np.clip(times / TILT_RISE_S, 0.0, 1.0)
    ease = np.exp(-np.maximum(times - TILT_RISE_S, 0.0) / max(0.4 * duration, 0.4))
    tilt = HEAD_ONSET_TILT * _strength(request.intensity) * rise * rise * (3 - 2 * rise) * ease
    bow = HEAD_BOW * request.intensity * progress**3
    return on * (bow - tilt)


def head_lift(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """Head pitch (rad, negative = back) added to the synthesized head [shape=(T,)]."""
    parts = (envelope(request, times), call_pulses(request, times), _inhalations(request, times))
    return _head_lift(request, times, parts)


def _head_lift(
    request: LaughRequest, times: np.ndarray, parts: tuple[np.ndarray, np.ndarray, np.ndarray]
) -> np.ndarray:
    """:func:`head_lift` from the laugh's envelope, call pulses and inhalations."""
    on, pulses, inhale = parts
    bob = HEAD_CALL_BOB * request.intensity * pulses
    bob *= on
    return _sway(request, times, on) - bob - INHALE_HEAD * inhale


def laughing_body(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """Head, torso and shoulder rotations of the laughing body [shape=(T, 10)], in
    :data:`LAUGHING_BODY_CHANNELS` order (rad).

    The torso leans with the head through the PD controllers (fed the head pitch with
    :func:`head_lift`, times :data:`PD_DISPLAY_GAIN`); here the inhalations extend the spine,
    and the neck takes that back.
    """
    on = envelope(request, times)
    inhale = _inhalations(request, times)
    pulses = call_pulses(request, times)
    torso = -INHALE_LIFT * inhale
    shoulders = SHOULDER_SHAKE * request.intensity * on * pulses
    shoulders = shoulders + INHALE_SHOULDERS * inhale
    columns = [_head_lift(request, times, (on, pulses, inhale))]
    columns += [weight * torso for weight in TORSO_WEIGHTS.values()]
    columns.append(-torso)
    columns += [weight * shoulders for weight in CLAVICLE_WEIGHTS.values()]
    return np.column_stack(columns)
