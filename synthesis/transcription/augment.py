"""Recordings as other voices, microphones and rooms would give them.

The simulated corpus has one room (white noise at -75 dBFS) and laughlab's two voices; a
transcriber trained on it alone learns that silence is exactly that noise and that formants sit
where laughlab's filters put them. Training also on changed copies (multi-condition training)
teaches it what stays: :func:`change_voice` applies each change, :func:`random_change` draws
the changes training uses. The held-out "other voice" test applies stronger changes, outside
the training ranges (see :mod:`synthesis.evaluation.transcription`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synthesis.audio import resample


@dataclass(frozen=True, slots=True)
class VoiceChange:
    """One change of a recording.

    Attributes
    ----------
    factor : float
        Played back this many times as fast: F0 and formants × factor, durations ÷ factor
        (a shorter or longer vocal tract and larynx).
    tilt : float
        First-order filter ``1 - tilt · z⁻¹`` (positive: brighter, negative: duller).
    noise_db : float
        Level of added noise (dBFS RMS).
    noise_colour : float
        Pole of the noise's first-order filter (0 white, towards 1 pink-brown).
    clip : float
        Clipped at this share of the peak (1 = not clipped), then scaled back to 0.9.
    dc : float
        Offset added to every sample.
    """

    factor: float = 1.0
    tilt: float = 0.0
    noise_db: float = -80.0
    noise_colour: float = 0.0
    clip: float = 1.0
    dc: float = 0.0


def change_voice(
    samples: np.ndarray, sample_rate: int, change: VoiceChange, *, seed: int
) -> np.ndarray:
    """``samples`` changed by ``change``, at the same ``sample_rate`` [shape=(n / factor,)]."""
    from scipy.signal import lfilter

    rng = np.random.default_rng(seed)
    audio = np.asarray(samples, dtype=np.float64)
    if change.factor != 1.0:
        audio = resample(audio, round(sample_rate * change.factor), sample_rate)
        audio = audio.astype(np.float64)
    audio = lfilter([1.0, -change.tilt], [1.0], audio)
    if change.clip < 1.0:
        limit = change.clip * (float(np.max(np.abs(audio))) or 1.0)
        audio = np.clip(audio, -limit, limit) / limit * 0.9
    noise = lfilter([1.0], [1.0, -change.noise_colour], rng.normal(0.0, 1.0, audio.size))
    noise *= 10 ** (change.noise_db / 20) / max(float(np.std(noise)), 1e-12)
    return audio + noise + change.dc


def random_change(rng: np.random.Generator) -> VoiceChange:
    """A change drawn for training: a modestly other voice, microphone tilt and room noise."""
    return VoiceChange(
        factor=float(rng.uniform(0.9, 1.12)),
        tilt=float(rng.uniform(-0.5, 0.5)),
        noise_db=float(rng.uniform(-75.0, -45.0)),
        noise_colour=float(rng.uniform(0.0, 0.95)),
    )
