"""How the laughter voice produces each pseudo-phoneme: its source and its vocal-tract filter.

Each class gets a :class:`Articulation`: which sources it uses (glottal pulses, aspiration
noise, a burst) and a formant set. Formant values are those of a mid-to-high adult voice
(laughter is produced with a raised larynx and a wide-open mouth), so /a/-like calls have a high
F1. Filters are cascades of second-order resonators (Klatt 1980), which give the natural relative
formant amplitudes without a per-formant gain table.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Final, Literal

import numpy as np
from scipy import signal

from synthesis.model import Phoneme
from synthesis.phonemes import VOICED

Burst = Literal["none", "click", "release"]


@dataclass(frozen=True, slots=True)
class Articulation:
    """The voice's recipe for one pseudo-phoneme class.

    Parameters
    ----------
    formants : tuple of (frequency, bandwidth) pairs, Hz
        Resonances of the vocal tract, lowest first.
    antiformant : (frequency, bandwidth) or None
        A zero pair (nasal coupling); ``None`` for oral sounds.
    voiced : bool
        Whether the glottal source runs (on frames the prosody marks voiced).
    noise : float
        Aspiration noise level relative to the glottal source (1 = as loud); for unvoiced
        classes the noise is the whole sound.
    burst : {"none", "click", "release"}
        A transient: a click in the segment's first third, or a plosive release near its end.
    closing : float
        Fraction of the glottal open phase spent closing: smaller is a sharper closure, hence a
        brighter, more pressed voice.
    jitter : float
        Standard deviation of the cycle-to-cycle F0 perturbation (relative).
    shimmer : float
        Standard deviation of the cycle-to-cycle amplitude perturbation (relative).
    highpass : float
        Cut-off (Hz) of a high-pass in front of the resonators; 0 for none.
    turbulence : float
        Level of a high-frequency turbulence noise (air forced through the nostrils or teeth)
        beside the resonant noise, relative to it; unvoiced classes only.
    jaw : bool
        Whether the jaw opens and closes with the call, sweeping F1
        (:data:`synthesis.voice.tract.JAW_SWING`); not for closed-mouth sounds.
    """

    formants: tuple[tuple[float, float], ...]
    antiformant: tuple[float, float] | None = None
    voiced: bool = True
    noise: float = 0.25
    burst: Burst = "none"
    closing: float = 0.08
    jitter: float = 0.018
    shimmer: float = 0.15
    highpass: float = 0.0
    turbulence: float = 0.0
    jaw: bool = True


_UPPER: Final = ((3600.0, 250.0), (4600.0, 300.0), (5600.0, 450.0))

SCHWA: Final = ((700.0, 100.0), (1500.0, 120.0), (2600.0, 170.0))
"""The central vowel (the ``vowel`` class): most laugh calls are close to it."""

CENTRALISATION: Final = 0.75
"""How far the F1 and F2 of a laugh's /a/, /e/, /i/, /o/ lie towards the central vowel, in log
frequency: laughing vowels are only loosely articulated (Bachorowski, Smoski & Owren 2001;
Szameitat et al. 2009), so the class keeps its quality without the distinct vowels that make a
string of calls sound like speech."""


def _laughing(formants: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
    """A vowel's formants as laughed: F1 and F2 moved :data:`CENTRALISATION` towards schwa."""
    return tuple(
        (f ** (1 - CENTRALISATION) * SCHWA[k][0] ** CENTRALISATION if k < 2 else f, b)
        for k, (f, b) in enumerate(formants)
    )


ARTICULATIONS: Final[dict[str, Articulation]] = {
    "a": Articulation(_laughing(((850.0, 110.0), (1300.0, 120.0), (2800.0, 170.0), *_UPPER))),
    "e": Articulation(_laughing(((560.0, 90.0), (1850.0, 130.0), (2700.0, 170.0), *_UPPER))),
    "ic": Articulation(
        _laughing(((340.0, 80.0), (2350.0, 140.0), (3000.0, 200.0), *_UPPER)), noise=0.2
    ),
    "o": Articulation(_laughing(((560.0, 100.0), (920.0, 110.0), (2650.0, 170.0), *_UPPER))),
    "vowel": Articulation((*SCHWA, *_UPPER)),
    # A cackle is pressed and bright: the sharpest glottal closure, less breath.
    "cackle": Articulation(
        _laughing(((780.0, 100.0), (1750.0, 120.0), (2900.0, 160.0), *_UPPER)),
        noise=0.1,
        closing=0.06,
    ),
    # A grunt is a low, creaky pulse with the mouth closed: a murmur's low F1 and nasal zero, a
    # tense glottis (sharp closure) and strongly irregular cycles, little breath.
    "grunt": Articulation(
        ((330.0, 130.0), (1100.0, 250.0), (2300.0, 350.0), (3300.0, 450.0)),
        antiformant=(800.0, 250.0),
        noise=0.15,
        closing=0.1,
        jitter=0.06,
        shimmer=0.3,
        jaw=False,
    ),
    # A nasal murmur: low F1, the oral cavity closed off by a zero near 1 kHz, damped highs.
    "nasal": Articulation(
        ((270.0, 90.0), (1150.0, 300.0), (2300.0, 400.0), (3400.0, 500.0)),
        antiformant=(850.0, 200.0),
        noise=0.08,
        closing=0.3,
        jaw=False,
    ),
    # A snort: air forced out through the nose, the mouth closed; noise through the nasal
    # resonance (~300 Hz, the oral cavity a side branch with its zero) and turbulence at the
    # nostrils.
    "ne": Articulation(
        ((320.0, 250.0), (1000.0, 350.0), (2400.0, 500.0)),
        antiformant=(750.0, 250.0),
        voiced=False,
        noise=1.0,
        highpass=120.0,
        turbulence=0.25,
    ),
    # Inhaled air: turbulence at the glottis and the teeth, no low resonance, a hiss.
    "inhalation": Articulation(
        ((1700.0, 500.0), (3300.0, 700.0), (5200.0, 1100.0)),
        voiced=False,
        noise=1.0,
        highpass=900.0,
    ),
    "click": Articulation(
        ((2000.0, 600.0), (3800.0, 900.0)), voiced=False, noise=0.0, burst="click", highpass=1200.0
    ),
    "plosive": Articulation(
        ((1500.0, 500.0), (3200.0, 800.0)),
        voiced=False,
        noise=0.0,
        burst="release",
        highpass=600.0,
    ),
}
"""Recipes by pseudo-phoneme (``fricative`` uses the next call's vowel as an /h/, or
``inhalation``; ``silence`` and ``glotstop`` make no sound)."""

ASPIRATION_DAMPING: Final = 3.0
"""Bandwidth factor of the tract for aspiration and whisper noise (glottis open)."""

SILENT: Final[frozenset[str]] = frozenset({"silence", "glotstop"})
"""Classes that produce no sound: a pause, or the closure of a glottal stop."""

H_MAX_SECONDS: Final = 0.2
"""A fricative shorter than this before a voiced call is its /h/ onset; longer ones (and any
not followed by a call) are inhalations or exhalations with their own hiss."""


def shaped(articulation: Articulation, *, formant_scale: float, opening: float) -> Articulation:
    """``articulation`` in a vocal tract ``formant_scale`` times the reference's formants, its
    mouth ``opening`` times as wide (F1 rises as the jaw drops)."""
    formants = tuple(
        (f * formant_scale * (opening if k == 0 else 1.0), b * formant_scale)
        for k, (f, b) in enumerate(articulation.formants)
    )
    return replace(articulation, formants=formants)


def resonator_sos(frequency: float, bandwidth: float, sample_rate: float) -> np.ndarray:
    """One second-order resonator with unit gain at 0 Hz, as a second-order section.

    Returns
    -------
    sos : np.ndarray [shape=(1, 6)]
    """
    radius = math.exp(-math.pi * bandwidth / sample_rate)
    angle = 2.0 * math.pi * frequency / sample_rate
    a1, a2 = -2.0 * radius * math.cos(angle), radius * radius
    return np.array([[1.0 + a1 + a2, 0.0, 0.0, 1.0, a1, a2]])


def antiresonator_sos(frequency: float, bandwidth: float, sample_rate: float) -> np.ndarray:
    """A zero pair with unit gain at 0 Hz (the inverse of :func:`resonator_sos`).

    Returns
    -------
    sos : np.ndarray [shape=(1, 6)]
    """
    resonator = resonator_sos(frequency, bandwidth, sample_rate)[0]
    gain = resonator[0]
    return np.array([[1.0 / gain, resonator[4] / gain, resonator[5] / gain, 1.0, 0.0, 0.0]])


def articulation_sos(
    articulation: Articulation, sample_rate: float, *, damping: float = 1.0
) -> np.ndarray:
    """The vocal-tract filter of ``articulation`` at ``sample_rate``, normalised to unit power.

    ``damping`` multiplies the formant bandwidths (an open glottis damps the tract).

    Resonances at or above 0.45 of the sample rate are dropped (they would alias). The filter is
    scaled so that white noise keeps its power: the loudness stage then only has to follow the
    requested energy, not undo each class's own gain.

    Returns
    -------
    sos : np.ndarray [shape=(S, 6)]
    """
    # Every render asks for the same few designs: cache them, hand out copies.
    return _cached_sos(articulation, float(sample_rate), float(damping)).copy()


@lru_cache(maxsize=256)
def _cached_sos(articulation: Articulation, sample_rate: float, damping: float) -> np.ndarray:
    nyquist_guard = 0.45 * sample_rate
    sections = [
        resonator_sos(f, b * damping, sample_rate)
        for f, b in articulation.formants
        if f < nyquist_guard
    ]
    if articulation.antiformant is not None and articulation.antiformant[0] < nyquist_guard:
        sections.append(antiresonator_sos(*articulation.antiformant, sample_rate))
    if articulation.highpass > 0:
        sections.append(
            signal.butter(2, articulation.highpass, "highpass", fs=sample_rate, output="sos")
        )
    sos = np.vstack(sections)
    impulse = np.zeros(int(0.05 * sample_rate))
    impulse[0] = 1.0
    response = signal.sosfilt(sos, impulse)
    sos[0, :3] /= math.sqrt(float(np.sum(response**2)))
    return sos


TURBULENCE_HZ: Final = 2500.0
"""Lower edge of the turbulence noise of an :class:`Articulation`."""


def turbulence_sos(sample_rate: float) -> np.ndarray:
    """The filter of the turbulence noise: a high-pass at :data:`TURBULENCE_HZ`, unit power.

    Returns
    -------
    sos : np.ndarray [shape=(S, 6)]
    """
    return _cached_turbulence(float(sample_rate)).copy()


@lru_cache(maxsize=16)
def _cached_turbulence(sample_rate: float) -> np.ndarray:
    cutoff = min(TURBULENCE_HZ, 0.4 * sample_rate)
    sos = signal.butter(2, cutoff, "highpass", fs=sample_rate, output="sos")
    impulse = np.zeros(int(0.05 * sample_rate))
    impulse[0] = 1.0
    sos[0, :3] /= math.sqrt(float(np.sum(signal.sosfilt(sos, impulse) ** 2)))
    return sos


def is_h(phonemes: Sequence[Phoneme], k: int) -> bool:
    """Whether the fricative at ``k`` is the /h/ onset of a voiced call (see H_MAX_SECONDS)."""
    if phonemes[k].label != "fricative" or k + 1 >= len(phonemes):
        return False
    return phonemes[k].duration < H_MAX_SECONDS and phonemes[k + 1].label in VOICED
