"""Smiles for the control conditions: the polite smile and the amused smile.

Ochs & Pelachaud (2012), and Ambadar et al. (2009) on which they build: a **polite** smile is a
lip-corner raise (AU12) of small amplitude, short, with the mouth closed and no cheek raise; an
**amused** smile adds the cheek raiser and eye squint of the Duchenne display (AU6), is larger and
longer, and may part the lips a little. Both have an onset, an apex and an offset; the envelope
rises and falls with a raised cosine so the face never jumps.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import channel_unit
from synthesis.model import Track

SmileKind = Literal["polite", "amused"]


@dataclass(frozen=True, slots=True)
class SmileShape:
    """Apex FAP values (FAPU) and default timing (s) of one kind of smile."""

    apex: dict[str, float]
    onset: float
    apex_hold: float
    offset: float


SMILES: dict[str, SmileShape] = {
    "polite": SmileShape(
        apex={
            "raise_l_cornerlip": 110.0,
            "raise_r_cornerlip": 110.0,
            "raise_l_cornerlip_o": 120.0,
            "raise_r_cornerlip_o": 120.0,
            "stretch_l_cornerlip": 60.0,
            "stretch_r_cornerlip": 60.0,
            "stretch_l_cornerlip_o": 65.0,
            "stretch_r_cornerlip_o": 65.0,
        },
        onset=0.35,
        apex_hold=0.6,
        offset=0.45,
    ),
    "amused": SmileShape(
        apex={
            "raise_l_cornerlip": 210.0,
            "raise_r_cornerlip": 210.0,
            "raise_l_cornerlip_o": 230.0,
            "raise_r_cornerlip_o": 230.0,
            "stretch_l_cornerlip": 110.0,
            "stretch_r_cornerlip": 110.0,
            "stretch_l_cornerlip_o": 120.0,
            "stretch_r_cornerlip_o": 120.0,
            "lift_l_cheek": 160.0,
            "lift_r_cheek": 160.0,
            "close_b_l_eyelid": 260.0,
            "close_b_r_eyelid": 260.0,
            "close_t_l_eyelid": 150.0,
            "close_t_r_eyelid": 150.0,
            "open_jaw": 70.0,
            "lower_t_midlip": -25.0,
            "raise_b_midlip": -30.0,
        },
        onset=0.5,
        apex_hold=1.6,
        offset=0.8,
    ),
}
"""The two smiles. Lower-eyelid FAPs raise the lid (squint); 1024 IRISD would close it."""

SMILE_CHANNELS: tuple[str, ...] = tuple(dict.fromkeys(k for s in SMILES.values() for k in s.apex))


def smile_envelope(
    times: np.ndarray, *, onset: float, apex_hold: float, offset: float
) -> np.ndarray:
    """0 → 1 → 0 with raised-cosine onset and offset [shape=(T,)]; t = 0 starts the onset."""
    rise = np.clip(times / onset, 0.0, 1.0)
    fall = np.clip((times - onset - apex_hold) / offset, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * rise) - (0.5 - 0.5 * np.cos(np.pi * fall))


def smile(
    kind: SmileKind,
    *,
    fps: float,
    intensity: float = 1.0,
    duration: float | None = None,
) -> Track:
    """A polite or amused smile as a track of :data:`SMILE_CHANNELS` (FAPU).

    Parameters
    ----------
    kind : {"polite", "amused"}
    fps : float
    intensity : float
        In [0, 1]; scales the apex.
    duration : float or None
        Total seconds; the apex hold stretches or shrinks (onset and offset are kept, shortened
        proportionally if the smile is shorter than both). Default: the kind's own timing.
    """
    if kind not in SMILES:
        raise SynthesisError(f"smile kind {kind!r} must be 'polite' or 'amused'")
    if not 0.0 <= intensity <= 1.0:
        raise SynthesisError(f"intensity={intensity!r} must be in [0, 1]")
    shape = SMILES[kind]
    onset, hold, offset = shape.onset, shape.apex_hold, shape.offset
    if duration is not None:
        if not duration > 0:
            raise SynthesisError(f"smile duration={duration!r} must be > 0")
        ramps = onset + offset
        scale = min(1.0, duration / ramps)
        onset, offset, hold = onset * scale, offset * scale, max(0.0, duration - ramps)
    total = onset + hold + offset
    times = np.arange(round(total * fps)) / fps
    envelope = smile_envelope(times, onset=onset, apex_hold=hold, offset=offset) * intensity
    apex = np.array([shape.apex.get(c, 0.0) for c in SMILE_CHANNELS])
    units = [channel_unit(c) for c in SMILE_CHANNELS]
    return Track.from_names(fps, SMILE_CHANNELS, units, np.outer(envelope, apex))
