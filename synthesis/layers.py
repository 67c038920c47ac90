"""What the realizer lays over the three models: the Duchenne display, and how layers combine.

The corpus holds lips, jaw, head and brows; laughter also shows on the face as the Duchenne
display (Ekman, Davidson & Friesen 1990; Ruch & Ekman 2001): lip corners pulled up and back,
cheeks raised, eyes squinted (AU12 + AU6), held through the whole laugh with onset and offset
ramps (:func:`duchenne_face`). It grows with intensity — the eyes narrow at every intensity —
and above :data:`FROWN_FROM` closes the eyes further and lowers the brows into a frown (AU4).
The mouth's part follows the lips' own motion frame by frame (:func:`duchenne_mouth`): the
corners rise as far as each call opens the jaw, so the corner pull wins over the jaw's pull
down, and between the calls of a bout the lips stay parted. :class:`ChannelLayout` combines
layers of channels (a laugh, idle motion, a smile) into one animation's columns, offline and
frame by frame alike.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import LIP_JAW_CHANNELS, channel_unit
from synthesis.model import Animation, Channel, LaughRequest

DUCHENNE_CHANNELS = (
    "raise_l_cornerlip",
    "raise_r_cornerlip",
    "raise_l_cornerlip_o",
    "raise_r_cornerlip_o",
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
    "lower_t_midlip",
    "lower_t_midlip_o",
    "lower_t_lip_lm",
    "lower_t_lip_rm",
    "lower_t_lip_lm_o",
    "lower_t_lip_rm_o",
)
CORNER_RAISE = 110.0
"""Lip-corner raise (AU12, MNS-FAPU) held through a laugh of intensity 1, on top of the lips'
own motion."""
CORNER_STRETCH = 110.0
"""Least lip-corner stretch (AU12, MW-FAPU) while a laugh of intensity 1 is fully on: the
corners are pulled back at least this far (a vowel's own stretch is not added to, or the skin
beside the corners bunches until it folds)."""
UPPER_LIP_RAISE = 45.0, 75.0
"""Upper-lip raise (MNS-FAPU) at the middle and at the sides, held through a laugh of intensity
1: the corner pull lifts the upper lip with it, baring the upper teeth and curving the mouth's
outline upwards instead of leaving it a flat line."""
CHEEK_LIFT = 230.0
"""Cheek raise (ENS-FAPU) of a laugh of intensity 1 at full activation (AU6)."""
LOWER_LID_SQUINT = 360.0
"""Lower-lid raise (IRISD-FAPU) at intensity 1: the eye squint of AU6."""
EYE_CLOSING = 300.0
"""Upper-lid closure (IRISD-FAPU) at intensity 1, at every intensity: the eyes narrow from above
as well as from below in any laugh."""
STRONG_EYE_CLOSING = 200.0
"""Further upper-lid closure reached at intensity 1 above :data:`FROWN_FROM`: eyes half closed."""
FROWN_SQUEEZE, FROWN_LOWER = 45.0, -55.0
"""Brow squeeze (ES-FAPU) and inner-brow lowering (ENS-FAPU) at intensity 1 (AU4)."""
FROWN_FROM = 0.6
"""Intensity above which eyes close further and brows frown (Niewiadomski & Pelachaud 2012)."""
ONSET_S, OFFSET_S = 0.15, 0.6
IDLE_AMPLITUDE = 0.5
"""Breathing and idle head motion under a laugh (blinks stay whole)."""

MOUTH_CHANNELS = (
    "open_jaw",
    "raise_l_cornerlip",
    "raise_r_cornerlip",
    "raise_l_cornerlip_o",
    "raise_r_cornerlip_o",
    "stretch_l_cornerlip",
    "stretch_r_cornerlip",
    "stretch_l_cornerlip_o",
    "stretch_r_cornerlip_o",
    "raise_b_lip_lm",
    "raise_b_lip_rm",
    "raise_b_lip_lm_o",
    "raise_b_lip_rm_o",
)
"""Channels of :func:`duchenne_mouth`, which follows the lips' own motion frame by frame."""
JAW_FLOOR = 150.0
"""Least jaw opening (MNS-FAPU) while a laugh of intensity 1 is fully on: between calls of a
bout the lips part but do not shut."""
CORNER_JAW_LIFT = 0.18
"""Corner raise (MNS-FAPU) per unit of jaw opening while the laugh is on: the jaw's rotation
drags the corners down, so the corner pull grows with it and wins (no dropped, boxy mouth).
Much more bunches the skin beside the corners until it folds over."""
LOWER_LIP_CURVE = 0.35
"""Share of the lower lip's midline drop taken back at its sides: its outline curves like a
smile's (U-shaped) instead of dropping flat with the jaw."""


def _loudness(request: LaughRequest, times: np.ndarray, *, width: int) -> np.ndarray:
    """The calls' loudness in [0, 1] at ``times`` [shape=(T,)], smoothed over ``width`` frames
    of the prosody (0 without prosody)."""
    loudness = np.zeros_like(times)
    if request.prosody is not None and request.prosody.n_frames:
        prosody = request.prosody
        level = np.log(np.maximum(prosody.energy, 1e-4) / 1e-4) / np.log(5e-2 / 1e-4)
        kernel = np.hanning(width) / np.hanning(width).sum()
        # Zero-padded like mode="same", but valid for laughs shorter than the kernel.
        half = width // 2
        padded = np.pad(np.clip(level, 0.0, 1.0), (half, width - 1 - half))
        smooth = np.convolve(padded, kernel, mode="valid")
        loudness = np.interp(times, np.arange(prosody.n_frames) / prosody.rate, smooth)
    return loudness


def envelope(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """The laugh's slow envelope in [0, 1] [shape=(T,)]: raised-cosine onset, slower offset."""
    rise = np.clip(times / ONSET_S, 0.0, 1.0)
    fall = np.clip((request.duration - times) / OFFSET_S, 0.0, 1.0)
    return np.sin(0.5 * np.pi * np.minimum(rise, fall)) ** 2


def call_pulses(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """Each call's exhalation pulse in [0, 1] at ``times`` [shape=(T,)] (70 ms smoothing)."""
    return _loudness(request, times, width=7)


def activation(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """How much the face is 'in the laugh' at ``times``, in [0, 1] [shape=(T,)].

    The slow :func:`envelope` over the whole laugh, lifted by the loudness of the calls so that
    cheeks and eyes pulse a little with them.
    """
    return envelope(request, times) * (0.75 + 0.25 * _loudness(request, times, width=15))


def duchenne_face(
    request: LaughRequest, times: np.ndarray, on: np.ndarray | None = None
) -> np.ndarray:
    """Corners, upper lip, cheeks, eyelids and frown of the laughing face
    [shape=(T, len(DUCHENNE_CHANNELS))], given the laugh's :func:`activation` ``on`` at
    ``times`` if it is at hand."""
    on = activation(request, times) if on is None else on
    a = on * request.intensity
    strong = max(0.0, request.intensity - FROWN_FROM) / (1.0 - FROWN_FROM)
    a_strong = on * strong
    upper_middle, upper_sides = UPPER_LIP_RAISE
    closing = EYE_CLOSING * a + STRONG_EYE_CLOSING * a_strong
    columns = [
        *[CORNER_RAISE * a] * 4,
        *[CHEEK_LIFT * a] * 2,
        *[LOWER_LID_SQUINT * a] * 2,
        *[closing] * 2,
        *[FROWN_SQUEEZE * a_strong] * 2,
        *[FROWN_LOWER * a_strong] * 2,
        *[-upper_middle * a] * 2,
        *[-upper_sides * a] * 4,
    ]
    return np.column_stack(columns)


_PICKED = np.array([LIP_JAW_CHANNELS.index(name) for name in MOUTH_CHANNELS[:9]] + [
    # the lower lip's sides (raise_b_lip_lm, _rm, then their _o pair) take back a share of
    # the drop of their contour's middle
    LIP_JAW_CHANNELS.index(name) for name in ("raise_b_midlip",) * 2 + ("raise_b_midlip_o",) * 2
], dtype=np.intp)  # fmt: skip
"""The lip value each column of :func:`duchenne_mouth` depends on."""
_JAW = int(_PICKED[0])
_ZERO, _FOUR = [0.0], [0.0] * 4
_THRESHOLD = np.array([JAW_FLOOR, *_FOUR, *[CORNER_STRETCH] * 4, *_FOUR])
_SHARE_ON = np.array([*_ZERO, *[1.0] * 4, *_FOUR, *[LOWER_LIP_CURVE] * 4])
_HELD = np.array([1.0, *_FOUR, *[1.0] * 4, *_FOUR])


def duchenne_mouth(lips: np.ndarray, on: np.ndarray, intensity: float) -> np.ndarray:
    """What the Duchenne display does to the lips' own motion, frame by frame.

    Parameters
    ----------
    lips : np.ndarray [shape=(T, len(LIP_JAW_CHANNELS))]
        The lip/jaw values of the frames (the contextual Gaussian means).
    on : np.ndarray [shape=(T,)]
        The laugh's :func:`activation` at those frames.
    intensity : float

    Returns
    -------
    np.ndarray [shape=(T, len(MOUTH_CHANNELS))]
        Added to the lips: the jaw kept open to :data:`JAW_FLOOR`, corners pulled up as far
        as the jaw opens (and never pulled down by the lips' own motion) and back to at least
        :data:`CORNER_STRETCH`, the lower lip's sides raised towards a smile's curve.

    Notes
    -----
    Each column is ``max(threshold · a − lip, 0)`` (a = activation × intensity) scaled by the
    activation or held, the corners adding :data:`CORNER_JAW_LIFT` times the jaw's opening:
    a dozen array operations per block, since the live stream calls it for every frame.
    """
    a = on[:, None] * intensity
    out = np.maximum(_THRESHOLD * a - lips[:, _PICKED], 0.0)
    out *= on[:, None] * _SHARE_ON + _HELD
    opening = np.maximum(lips[:, _JAW] + out[:, 0], 0.0)
    out[:, 1:5] += (CORNER_JAW_LIFT * on * opening)[:, None]
    return out


Columns = np.ndarray | slice
"""Columns of a layer or of the output: a slice where they run in order (a view, cheaper to
index a live frame with), else an index array."""


def _columns(indices: np.ndarray) -> Columns:
    if indices.size and np.array_equal(indices, np.arange(indices[0], indices[0] + indices.size)):
        return slice(int(indices[0]), int(indices[0]) + indices.size)
    return indices


@dataclass(frozen=True, slots=True)
class ChannelLayout:
    """How layers of channels combine into one animation's columns.

    Channels of the same name add up (a smile on a laugh, idle head motion on the laugh's),
    except eyelid closures (``close_*``), which take the maximum and stop at 1024 (shut).
    Index arrays are prepared once, so combining a single live frame costs a few microseconds.
    """

    names: tuple[str, ...]
    added: tuple[tuple[Columns, Columns], ...]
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
            added.append((_columns(source[~closing]), _columns(target[~closing])))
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

    def add(self, rows: np.ndarray, layer: int, values: np.ndarray) -> None:
        """Add layer ``layer``'s values [shape=(T, C_layer)] into combined ``rows``
        [shape=(T, len(names))] in place, after :meth:`apply` was given zeros for it: a layer
        that is known later than the others. Its channels must add up (no eyelid closures)."""
        source, target = self.added[layer]
        if self.maxed[layer][0].size:
            raise SynthesisError(f"layer {layer} has eyelid closures: it cannot be added later")
        rows[:, target] += values[:, source]

    def animation(self, fps: float, values: np.ndarray) -> Animation:
        """An animation of combined ``values`` [shape=(T, len(names))] (from :meth:`apply`)."""
        return Animation(fps, _channels(self.names), values)


@functools.cache
def _channels(names: tuple[str, ...]) -> tuple[Channel, ...]:
    """The channels of a layout's names, made once per layout (they are immutable)."""
    return tuple(Channel(name, channel_unit(name)) for name in names)
