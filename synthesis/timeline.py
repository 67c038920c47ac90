"""Laying several performances on one clock: speech, smiles and laughs over idle motion.

:func:`compose` places tracks at start times and combines overlapping channels the way the
realizer does (:class:`synthesis.layers.ChannelLayout`: values add up, eyelid closures take the
maximum), over idle motion that runs the whole time — so a riddle told, a pause and a laugh
become one animation with no frozen frame between them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.idle import IdleMotion
from synthesis.layers import ChannelLayout
from synthesis.model import Animation, Track


def compose(
    placements: Sequence[tuple[float, Track]],
    *,
    fps: float,
    duration: float | None = None,
    idle: IdleMotion | None = None,
) -> Animation:
    """One animation from ``(start_s, track)`` placements (each track at ``fps``).

    Parameters
    ----------
    placements : sequence of (float, Track)
        Where each track starts (s). Tracks may overlap; a track past ``duration`` is cut.
    fps : float
    duration : float or None
        Seconds of the result; default: up to the end of the last track.
    idle : IdleMotion or None
        Idle motion under everything (its clock is the result's: t = 0 at frame 0).
    """
    for start, track in placements:
        if track.fps != fps:
            raise SynthesisError(f"track at {start:.3f} s has fps {track.fps:g}, expected {fps:g}")
        if start < 0:
            raise SynthesisError(f"a track cannot start before 0 s (start={start!r})")
    end = max((round(s * fps) + t.n_frames for s, t in placements), default=0)
    n_frames = end if duration is None else round(duration * fps)
    layers: list[tuple[tuple[str, ...], np.ndarray]] = []
    for start, track in placements:
        first = round(start * fps)
        values = np.zeros((n_frames, len(track.channels)))
        count = max(0, min(track.n_frames, n_frames - first))
        values[first : first + count] = track.values[:count]
        layers.append((track.names, values))
    if idle is not None:
        layers.append((idle.channels, idle.sample(np.arange(n_frames) / fps)))
    if not layers:
        raise SynthesisError("nothing to compose: no placements and no idle motion")
    layout = ChannelLayout.of([names for names, _ in layers])
    return layout.animation(fps, layout.apply([values for _, values in layers]))
