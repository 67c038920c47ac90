"""What the realizer lays over the three models: the Duchenne display, and how layers combine.

The corpus holds lips, jaw, head and brows; laughter also shows on the face as the Duchenne
display (lip corners pulled, cheeks raised, eyes squinted: AU12 + AU6, :func:`duchenne_face`),
which grows with intensity and, above :data:`FROWN_FROM`, closes the eyes and lowers the brows
into a frown. :class:`ChannelLayout` combines layers of channels (a laugh, idle motion, a smile)
into one animation's columns, offline and frame by frame alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synthesis.faps import channel_unit
from synthesis.model import Animation, LaughRequest

DUCHENNE_CHANNELS = (
    "raise_l_cornerlip",
    "raise_r_cornerlip",
    "raise_l_cornerlip_o",
    "raise_r_cornerlip_o",
    "stretch_l_cornerlip",
    "stretch_r_cornerlip",
    "stretch_l_cornerlip_o",
    "stretch_r_cornerlip_o",
    "lift_l_cheek",
    "lift_r_cheek",
    "close_b_l_eyelid",
    "close_b_r_eyelid",
    "close_t_l_eyelid",
    "close_t_r_eyelid",
    "squeeze_l_eyebrow",
    "squeeze_r_eyebrow",
    "raise_l_i_eyebrow",
    "raise_r_i_eyebrow",
)
CORNER_RAISE, CORNER_STRETCH = 140.0, 60.0
"""Lip-corner pull (AU12) held through a laugh of intensity 1, on top of the lips' own motion:
MNS- and MW-FAPU (the open jaw of a call pulls the corners down; the smile stays)."""
CHEEK_LIFT = 220.0
"""Cheek raise (ENS-FAPU) of a laugh of intensity 1 at full activation (AU6)."""
LOWER_LID_SQUINT = 330.0
"""Lower-lid raise (IRISD-FAPU) at intensity 1: the eye squint of AU6."""
EYE_CLOSING = 520.0
"""Upper-lid closure (IRISD-FAPU) reached at intensity 1: eyes half closed in strong laughs."""
FROWN_SQUEEZE, FROWN_LOWER = 45.0, -55.0
"""Brow squeeze (ES-FAPU) and inner-brow lowering (ENS-FAPU) at intensity 1 (AU4)."""
FROWN_FROM = 0.6
"""Intensity above which eyes close and brows frown (Niewiadomski & Pelachaud 2012)."""
ONSET_S, OFFSET_S = 0.25, 0.6
IDLE_AMPLITUDE = 0.5
"""Breathing and idle head motion under a laugh (blinks stay whole)."""


def activation(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """How much the face is 'in the laugh' at ``times``, in [0, 1] [shape=(T,)].

    A slow envelope over the whole laugh (raised-cosine onset, slower offset), lifted by the
    loudness of the calls so that cheeks and eyes pulse a little with them.
    """
    duration = request.duration
    rise = np.clip(times / ONSET_S, 0.0, 1.0)
    fall = np.clip((duration - times) / OFFSET_S, 0.0, 1.0)
    envelope = np.sin(0.5 * np.pi * np.minimum(rise, fall)) ** 2
    loudness = np.zeros_like(times)
    if request.prosody is not None and request.prosody.n_frames:
        prosody = request.prosody
        level = np.log(np.maximum(prosody.energy, 1e-4) / 1e-4) / np.log(5e-2 / 1e-4)
        kernel = np.hanning(15) / np.hanning(15).sum()
        # Zero-padded like mode="same", but valid for laughs shorter than the kernel.
        padded = np.pad(np.clip(level, 0.0, 1.0), (7, 7))
        smooth = np.convolve(padded, kernel, mode="valid")
        loudness = np.interp(times, np.arange(prosody.n_frames) / prosody.rate, smooth)
    return envelope * (0.75 + 0.25 * loudness)


def duchenne_face(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """Cheeks, eyelids and frown of the laughing face [shape=(T, len(DUCHENNE_CHANNELS))]."""
    a = activation(request, times) * request.intensity
    strong = max(0.0, request.intensity - FROWN_FROM) / (1.0 - FROWN_FROM)
    a_strong = activation(request, times) * strong
    columns = [
        *[CORNER_RAISE * a] * 4,
        *[CORNER_STRETCH * a] * 4,
        CHEEK_LIFT * a,
        CHEEK_LIFT * a,
        LOWER_LID_SQUINT * a,
        LOWER_LID_SQUINT * a,
        EYE_CLOSING * a_strong,
        EYE_CLOSING * a_strong,
        FROWN_SQUEEZE * a_strong,
        FROWN_SQUEEZE * a_strong,
        FROWN_LOWER * a_strong,
        FROWN_LOWER * a_strong,
    ]
    return np.column_stack(columns)


@dataclass(frozen=True, slots=True)
class ChannelLayout:
    """How layers of channels combine into one animation's columns.

    Channels of the same name add up (a smile on a laugh, idle head motion on the laugh's),
    except eyelid closures (``close_*``), which take the maximum and stop at 1024 (shut).
    Index arrays are prepared once, so combining a single live frame costs a few microseconds.
    """

    names: tuple[str, ...]
    added: tuple[tuple[np.ndarray, np.ndarray], ...]
    """Per layer, (its columns, their output columns) that add up."""
    maxed: tuple[tuple[np.ndarray, np.ndarray], ...]
    """Per layer, (its columns, their output columns) that take the maximum."""
    closures: np.ndarray
    """Output columns that are eyelid closures."""

    @classmethod
    def of(cls, layers: list[tuple[str, ...]]) -> ChannelLayout:
        order: dict[str, int] = {}
        for names in layers:
            for name in names:
                order.setdefault(name, len(order))
        added, maxed = [], []
        for names in layers:
            closing = np.array([n.startswith("close_") for n in names], dtype=bool)
            source = np.arange(len(names))
            target = np.array([order[n] for n in names], dtype=np.intp)
            added.append((source[~closing], target[~closing]))
            maxed.append((source[closing], target[closing]))
        closures = np.array([i for n, i in order.items() if n.startswith("close_")], dtype=np.intp)
        return cls(tuple(order), tuple(added), tuple(maxed), closures)

    def apply(self, layers: list[np.ndarray]) -> np.ndarray:
        """Combine layer values [each shape=(T, C_layer)] → [shape=(T, len(names))]."""
        out = np.zeros((layers[0].shape[0], len(self.names)))
        for values, (source, target) in zip(layers, self.added, strict=True):
            out[:, target] += values[:, source]
        for values, (source, target) in zip(layers, self.maxed, strict=True):
            if source.size:
                out[:, target] = np.maximum(out[:, target], values[:, source])
        if self.closures.size:
            out[:, self.closures] = np.minimum(out[:, self.closures], 1024.0)
        return out

    def animation(self, fps: float, values: np.ndarray) -> Animation:
        """An animation of combined ``values`` [shape=(T, len(names))] (from :meth:`apply`)."""
        units = [channel_unit(n) for n in self.names]
        return Animation.from_names(fps, self.names, units, values)
