"""Lip motion for the agent's speech, from phoneme timings (text-to-speech or a label file).

Each phoneme maps to one of the MPEG-4 visemes' mouth shapes (:data:`VISEMES`, FAP targets in
FAPU). Coarticulation follows Cohen & Massaro (1993): every segment exerts a dominance
``D(t) = α · exp(−θ |t − centre|)`` around its centre, and the mouth at t is the
dominance-weighted mean of the targets, so neighbouring sounds shape each other (a rounded vowel
rounds the consonant before it) and closures still close (bilabials dominate strongly).

Phoneme symbols: espeak-ng's mnemonics (``-x``/``--pho`` output: ``a E e i O o u y @ m p b f v
s S z Z t d n l R r k g j w _``), SAMPA and most IPA letters; an unknown symbol gets the neutral
"mid" shape rather than failing, since TTS engines add symbols of their own.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import channel_unit
from synthesis.model import Track, check_fps

SPEECH_CHANNELS = (
    "open_jaw",
    "lower_t_midlip",
    "raise_b_midlip",
    "stretch_l_cornerlip",
    "stretch_r_cornerlip",
    "push_t_lip",
    "push_b_lip",
    "raise_l_cornerlip",
    "raise_r_cornerlip",
)

# open_jaw, lower_t_midlip, raise_b_midlip, stretch (both corners), push (both lips), corners up
VISEMES: dict[str, tuple[float, float, float, float, float, float]] = {
    "rest": (0, 0, 0, 0, 0, 0),
    "bilabial": (20, 60, 140, -10, 20, 0),  # p b m: lips pressed together
    "labiodental": (60, -20, 90, 0, -10, 0),  # f v: lower lip to upper teeth
    "dental": (120, -20, -40, 20, 0, 0),  # t d n l s z th
    "postalveolar": (110, -30, -50, -40, 60, 0),  # S Z tS dZ: lips forward
    "velar": (160, -10, -60, 10, 0, 0),  # k g ng R
    "open": (380, -40, -160, 40, 0, 10),  # a A
    "mid": (230, -30, -100, 40, 0, 5),  # E e @ schwa
    "spread": (140, -30, -60, 110, -10, 15),  # i j
    "rounded": (200, -20, -80, -90, 90, 0),  # o O 2 9 w
    "close_rounded": (120, -10, -40, -130, 130, 0),  # u y
}
"""Mouth shape per viseme class: (open_jaw, lower_t_midlip, raise_b_midlip, stretch, push,
corner raise) in FAPU."""

_CLASSES = (
    ("bilabial", "pbmɓʙ"),
    ("labiodental", "fvɱ"),
    ("postalveolar", "SZʃʒɕʑ"),
    ("velar", "kgNxGRʁʀqɡŋχ"),
    ("dental", "tdnlszTDrɾθðɹɬɲJ"),
    ("open", "aAɑæɐ&"),
    ("spread", "iIjɪʎ"),
    ("close_rounded", "uUyYʏʊʉɥ"),
    ("rounded", "oO29ɔøœɒw"),
    ("mid", "eE@3Vəɛɜʌ"),
)
# How strongly each class holds its shape against its neighbours (Cohen–Massaro α, θ).
_DOMINANCE = {"bilabial": (3.0, 30.0), "labiodental": (2.0, 30.0), "rest": (0.6, 10.0)}
_DEFAULT_DOMINANCE = (1.0, 25.0)


def viseme_class(symbol: str) -> str:
    """The viseme class of a phoneme symbol (espeak-ng, SAMPA or IPA); pauses are ``rest``."""
    text = symbol.strip().strip("'ˈˌ,:ː;").lstrip("_")
    if not text or symbol.strip().startswith("_"):
        return "rest"
    for name, letters in _CLASSES:
        if text[0] in letters:
            return name
    return "mid"


def speech_motion(
    phones: Sequence[tuple[str, float, float]],
    *,
    fps: float,
    duration: float | None = None,
    amplitude: float = 1.0,
) -> Track:
    """Lip and jaw motion for speech [channels :data:`SPEECH_CHANNELS`, FAPU].

    Parameters
    ----------
    phones : sequence of (symbol, start_s, end_s)
        Phoneme timings, e.g. from espeak-ng's phoneme events.
    fps : float
    duration : float or None
        Seconds to cover (default: the end of the last phone).
    amplitude : float
        Scales articulation (quiet or emphatic speech).
    """
    fps = check_fps(fps)
    for i, (symbol, start, end) in enumerate(phones):
        if not (np.isfinite(start) and np.isfinite(end) and end > start >= 0):
            raise SynthesisError(f"phone {i} ({symbol!r}) has bad times ({start!r}, {end!r})")
    total = duration if duration is not None else max((e for _, _, e in phones), default=0.0)
    times = np.arange(round(total * fps)) / fps
    targets = np.zeros((len(phones) + 1, 6))
    weights = np.full((times.size, len(phones) + 1), 1e-3)  # the rest pose, weakly everywhere
    for i, (symbol, start, end) in enumerate(phones):
        kind = viseme_class(symbol)
        alpha, theta = _DOMINANCE.get(kind, _DEFAULT_DOMINANCE)
        centre, half = 0.5 * (start + end), 0.5 * (end - start)
        distance = np.maximum(np.abs(times - centre) - half, 0.0)
        weights[:, i + 1] = alpha * np.exp(-theta * distance)
        targets[i + 1] = VISEMES[kind]
    shape = (weights @ targets) / weights.sum(axis=1, keepdims=True) * amplitude
    jaw, upper, lower, stretch, push, corner = shape.T
    values = np.column_stack([jaw, upper, lower, stretch, stretch, push, push, corner, corner])
    units = [channel_unit(c) for c in SPEECH_CHANNELS]
    return Track.from_names(fps, SPEECH_CHANNELS, units, values)
