"""A natural pitch and energy contour for a laugh request that carries none.

Laughter's F0 is high and falls across a bout (Bachorowski, Smoski & Owren 2001); each call
rises briefly at its onset and falls to its end; energy pulses with the calls (one smooth
exhalation pulse per call) and falls with F0. The /h/ onsets swell from nothing into their
call; inhalations and bursts get quiet noise-level energy of their own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.model import PROSODY_RATE, LaughRequest, Phoneme, Prosody, check_seed
from synthesis.phonemes import VOICED
from synthesis.voice.articulation import H_MAX_SECONDS, SILENT, is_h
from synthesis.voice.voices import DEFAULT_VOICE, VOICES, VoiceName, voice_profile

BOUT_GAP_SECONDS = 0.45
"""A pause (or an inhalation) at least this long between two calls starts a new bout."""

CLASS_PITCH = {"grunt": 0.45, "cackle": 1.3, "nasal": 0.9, "ic": 1.05}
"""F0 of a class relative to the bout's contour (grunts are low and creaky, about 125 Hz in
the male voice; cackles high)."""

CLASS_ENERGY = {"grunt": 0.7, "cackle": 1.1, "nasal": 0.45, "ic": 0.85}
"""Peak energy of a class relative to an /a/ call at the same place."""

NOISE_ENERGY = {"ne": 0.35, "click": 0.35, "plosive": 0.3, "inhalation": 0.15, "h": 0.3}
"""Energy of unvoiced sounds relative to the bout's first call."""

BOUT_FALL = (0.2, 0.35)
"""Log-F0 fall from a bout's first call to its last, at intensity 0, and its growth up to
intensity 1 (~3.5 to ~9.5 semitones)."""

DEFAULT_F0_MEAN = VOICES[DEFAULT_VOICE].f0_mean
"""Mean F0 (Hz) of the natural contour's bouts, that of the default voice."""


def with_prosody(
    request: LaughRequest,
    *,
    seed: int = 0,
    f0_mean: float | None = None,
    voice: VoiceName = DEFAULT_VOICE,
) -> LaughRequest:
    """``request`` carrying the prosody that both its lips and its voice follow.

    A request with measured prosody is returned as it is; one without gets the natural
    contour of :func:`natural_prosody` for ``seed``, in the register of ``voice`` (or at
    ``f0_mean`` Hz when given). This is the only place a missing contour is filled in: the
    realizer and the voice both call it with the performance's seed and voice, so the lips can
    never move on one contour while the sound follows another.
    """
    if request.prosody is not None:
        return request
    prosody = request_prosody(request, seed=seed, f0_mean=f0_mean, voice=voice)
    return LaughRequest(request.phonemes, prosody=prosody, intensity=request.intensity)


def request_prosody(
    request: LaughRequest,
    *,
    seed: int = 0,
    f0_mean: float | None = None,
    voice: VoiceName = DEFAULT_VOICE,
) -> Prosody:
    """The prosody :func:`with_prosody` gives ``request``: its own, or the natural contour."""
    profile = voice_profile(voice)
    if request.prosody is not None:
        return request.prosody
    return natural_prosody(
        request.phonemes,
        intensity=request.intensity,
        f0_mean=profile.f0_mean if f0_mean is None else f0_mean,
        seed=seed,
    )


def natural_prosody(
    phonemes: Sequence[Phoneme],
    *,
    intensity: float = 0.8,
    rate: float = PROSODY_RATE,
    f0_mean: float = DEFAULT_F0_MEAN,
    seed: int = 0,
) -> Prosody:
    """The pitch and energy contour a laugh would naturally have over ``phonemes``.

    Each voiced call gets a rising-then-falling F0 arc and an energy pulse; across a bout
    (calls separated by less than :data:`BOUT_GAP_SECONDS` and no inhalation) F0 and energy
    fall, and each later bout starts a little quieter. /h/ onsets, inhalations, ``ne`` and
    bursts get noise-level energy; silences and glottal stops none. ``intensity`` widens the
    pitch range and raises the loudness; ``seed`` varies the calls a little, as a real laugh
    does.

    Parameters
    ----------
    phonemes : sequence of Phoneme [shape=(K,)]
    intensity : float
        In [0, 1].
    rate : float
        Frames per second of the returned prosody.
    f0_mean : float
        Mean F0 of a bout, Hz (about 280 for men, 420 for women in laughter: see
        :data:`synthesis.voice.voices.VOICES`).
    seed : int

    Returns
    -------
    Prosody
        ``round(duration * rate)`` frames, frame ``i`` at time ``i / rate`` (the clock of
        :mod:`synthesis.prosody`); pitch 0 outside voiced classes, energy as RMS amplitude.
    """
    if not 0.0 <= intensity <= 1.0:
        raise SynthesisError(f"intensity={intensity!r} must be in [0, 1]")
    if not (math.isfinite(rate) and 1.0 <= rate <= 1000.0):
        raise SynthesisError(f"rate={rate!r} must be in 1..1000 frames/s")
    if not (math.isfinite(f0_mean) and 80.0 <= f0_mean <= 700.0):
        raise SynthesisError(f"f0_mean={f0_mean!r} must be in 80..700 Hz")
    phonemes = tuple(phonemes)
    if not phonemes:
        raise SynthesisError("natural_prosody needs at least one phoneme (got 0)")
    rng = np.random.default_rng(check_seed(seed))
    bounds = np.concatenate([[0.0], np.cumsum([p.duration for p in phonemes])])
    n_frames = round(bounds[-1] * rate)
    times = np.arange(n_frames) / rate
    segment = np.clip(np.searchsorted(bounds, times, side="right") - 1, 0, len(phonemes) - 1)
    pitch = np.zeros(n_frames)
    energy = np.zeros(n_frames)
    position, bout_peak = _bout_positions(phonemes, bounds)
    span = BOUT_FALL[0] + BOUT_FALL[1] * intensity
    # Frame RMS of a bout's first call: about -38 dBFS for a titter, -18 dBFS for a roar.
    loudness = 0.012 + 0.108 * intensity
    for k, phoneme in enumerate(phonemes):
        frames = np.flatnonzero(segment == k)
        if frames.size == 0:
            continue
        u = (times[frames] - bounds[k]) / phoneme.duration
        peak = loudness * bout_peak[k]
        if phoneme.label in VOICED:
            base = f0_mean * math.exp(span * (0.5 - position[k]) + 0.04 * rng.standard_normal())
            base *= CLASS_PITCH.get(phoneme.label, 1.0)
            pitch[frames] = base * np.exp((0.05 + 0.1 * intensity) * _call_arc(u))
            call_peak = peak * (1.0 - 0.45 * position[k]) * math.exp(0.1 * rng.standard_normal())
            energy[frames] = call_peak * CLASS_ENERGY.get(phoneme.label, 1.0) * _call_envelope(u)
        else:
            energy[frames] = peak * _noise_envelope(phonemes, k, u)
    # Within the range Praat tracks for laughlab (75..1000 Hz), with a margin.
    return Prosody(rate, np.clip(pitch, 80.0, 900.0) * (pitch > 0), energy)


def _bout_positions(
    phonemes: Sequence[Phoneme], bounds: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Each phoneme's place in its bout (0 at the first call, 1 at the last) and a level factor.

    The level factor is 1 for phonemes of the first bout and decays for later bouts, as a laugh
    episode runs out of breath.
    """
    calls = [k for k, p in enumerate(phonemes) if p.label in VOICED]
    position = np.zeros(len(phonemes))
    level = np.ones(len(phonemes))
    bouts: list[list[int]] = []
    for k in calls:
        if bouts and not _bout_break(phonemes, bounds, bouts[-1][-1], k):
            bouts[-1].append(k)
        else:
            bouts.append([k])
    for b, bout in enumerate(bouts):
        for j, k in enumerate(bout):
            position[k] = j / (len(bout) - 1) if len(bout) > 1 else 0.0
        start = bout[0] if b else 0
        level[start:] = 0.85**b
    return position, level


def _bout_break(phonemes: Sequence[Phoneme], bounds: np.ndarray, last: int, call: int) -> bool:
    """Whether a new bout starts at ``call`` after the call ``last``."""
    between = phonemes[last + 1 : call]
    if bounds[call] - bounds[last + 1] >= BOUT_GAP_SECONDS:
        return True
    return any(p.label == "fricative" and p.duration >= H_MAX_SECONDS for p in between)


def _call_arc(u: np.ndarray) -> np.ndarray:
    """Log-F0 shape of a call over its relative time ``u``: up from -0.3 to 1 by u = 0.3,
    then down to -0.8 at the end."""
    rise = -0.3 + 1.3 * 0.5 * (1 - np.cos(np.pi * np.clip(u / 0.3, 0, 1)))
    fall = 1.0 - 1.8 * 0.5 * (1 - np.cos(np.pi * np.clip((u - 0.3) / 0.7, 0, 1)))
    return np.where(u < 0.3, rise, fall)


def _call_envelope(u: np.ndarray) -> np.ndarray:
    """Energy of a call over its relative time ``u``: one smooth exhalation pulse, rising from
    and falling back to nothing (a call is not a syllable cut off at its end)."""
    return np.sin(np.pi * np.clip(u, 0, 1)) ** 1.2


def _noise_envelope(phonemes: Sequence[Phoneme], k: int, u: np.ndarray) -> np.ndarray:
    """Relative energy over an unvoiced segment (``u`` its relative time)."""
    label = phonemes[k].label
    if label in SILENT:
        return np.zeros_like(u)
    if label == "fricative" and is_h(phonemes, k):
        # Aspiration grows from nothing into the call it introduces.
        return NOISE_ENERGY["h"] * np.sin(0.5 * np.pi * np.clip(u, 0, 1)) ** 2
    if label == "ne":
        return NOISE_ENERGY["ne"] * _snort_envelope(np.clip(u, 0, 1))
    kind = "inhalation" if label == "fricative" else label
    return NOISE_ENERGY[kind] * np.sin(np.pi * np.clip(u, 0, 1)) ** 0.6


def _snort_envelope(u: np.ndarray) -> np.ndarray:
    """A nasal burst over its relative time ``u``: forced out within its first fifth, then
    dying away as the push ends (not the slow swell of a breath)."""
    attack = 0.2
    return np.where(
        u < attack, np.sin(0.5 * np.pi * u / attack) ** 2, ((1 - u) / (1 - attack)) ** 1.2
    )
