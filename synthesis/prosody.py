"""Prosody of a recording as Praat measures it: pitch and energy at a fixed frame rate.

Frame ``i`` describes time ``i / rate`` seconds (the frame's centre), the same clock as the laugh
request's segments, and a recording of ``d`` seconds gives ``round(d * rate)`` frames.

Pitch comes from Praat's autocorrelation pitch tracker (``Sound: To Pitch``) with a ceiling that
suits laughter (1000 Hz; laughter F0 goes far above speech); unvoiced frames are 0 Hz.

Energy is Praat's intensity (``Sound: To Intensity``, mean subtracted, minimum pitch 100 Hz)
converted from dB back to an RMS amplitude: ``2e-5 * 10 ** (dB / 20)``. Praat treats samples as
pascals and uses 2e-5 Pa as its 0 dB reference, so the result is the windowed RMS of the samples
themselves: a full-scale sine gives ~0.71, a normal laugh recording ~1e-3..5e-2 (the range Greta's
``energyFeature.txt`` files hold).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from synthesis.audio import read_audio
from synthesis.errors import SynthesisError
from synthesis.model import PROSODY_RATE, Prosody

INTENSITY_MINIMUM_PITCH = 100.0
"""Praat's default for intensity: its window (3.2 / 100 Hz = 32 ms) smooths out pitch periods."""

_REFERENCE_PRESSURE = 2e-5
"""Praat's 0 dB reference (Pa); samples are read as pascals."""

_PRAAT_SILENCE_DB = -300.0


def extract_prosody(
    samples: np.ndarray,
    sample_rate: float,
    *,
    rate: float = PROSODY_RATE,
    pitch_floor: float = 75.0,
    pitch_ceiling: float = 1000.0,
) -> Prosody:
    """Pitch (Hz, 0 = unvoiced) and energy (RMS amplitude) of a sound, through Praat.

    Parameters
    ----------
    samples : np.ndarray [shape=(n,) or (n, C)]
        Samples in [-1, 1]; several channels are averaged to mono.
    sample_rate : float
        Samples per second.
    rate : float
        Prosody frames per second (laughlab uses 100).
    pitch_floor, pitch_ceiling : float
        Range of the pitch search (Hz).

    Returns
    -------
    Prosody
        ``round(n / sample_rate * rate)`` frames; frame ``i`` describes time ``i / rate``.
        A sound too short for Praat's analysis windows gets 0 Hz pitch and its overall RMS as
        energy.

    Raises
    ------
    SynthesisError
        For non-finite samples or options out of range.
    """
    import parselmouth

    mono = _mono(samples)
    _check_options(sample_rate, rate, pitch_floor, pitch_ceiling)
    n_frames = round(mono.size / sample_rate * rate)
    times = np.arange(n_frames) / rate
    sound = parselmouth.Sound(mono, sampling_frequency=float(sample_rate))
    try:
        pitch = sound.to_pitch(
            time_step=1.0 / rate, pitch_floor=pitch_floor, pitch_ceiling=pitch_ceiling
        )
        intensity = sound.to_intensity(minimum_pitch=INTENSITY_MINIMUM_PITCH, time_step=1.0 / rate)
    except parselmouth.PraatError:
        # Praat refuses sounds shorter than its analysis windows (tens of milliseconds).
        rms = float(np.sqrt(np.mean(mono**2))) if mono.size else 0.0
        return Prosody(rate, np.zeros(n_frames), np.full(n_frames, rms))
    frequency = np.nan_to_num(pitch.selected_array["frequency"], nan=0.0)
    pitch_values = _nearest_frames(frequency, pitch.x1, 1.0 / rate, times)
    decibels = intensity.values[0]
    energy = _REFERENCE_PRESSURE * 10.0 ** (decibels / 20.0)
    # Praat reports digital silence as -300 dB; keep it exactly silent rather than 2e-20.
    energy[decibels <= _PRAAT_SILENCE_DB] = 0.0
    # Intensity is smooth, so linear interpolation (edge values held) aligns it to the grid.
    energy_values = np.interp(times, intensity.xs(), energy)
    return Prosody(rate, pitch_values, energy_values)


def prosody_from_file(path: str | Path, **options: float) -> Prosody:
    """Read a WAV, FLAC (any rate, any number of channels) and return :func:`extract_prosody`.

    Raises
    ------
    SynthesisError
        If the file is missing or not a sound; the message starts with the path.
    """
    samples, sample_rate = read_audio(path)
    try:
        return extract_prosody(samples, sample_rate, **options)
    except SynthesisError as error:
        raise SynthesisError(f"{path}: {error}") from None


def _mono(samples: np.ndarray) -> np.ndarray:
    array = np.asarray(samples, dtype=np.float64)
    if array.ndim == 2:
        array = array.mean(axis=1)
    if array.ndim != 1:
        raise SynthesisError(f"samples must have shape (n,) or (n, C), got {array.shape}")
    if not np.isfinite(array).all():
        index = int(np.argmin(np.isfinite(array)))
        raise SynthesisError(
            f"samples must be finite; value {float(array[index])!r} at index {index}"
        )
    return array


def _check_options(sample_rate: float, rate: float, floor: float, ceiling: float) -> None:
    for name, value in (("sample_rate", sample_rate), ("rate", rate), ("pitch_floor", floor)):
        if not (np.isfinite(value) and value > 0):
            raise SynthesisError(f"{name}={value!r} must be > 0")
    if not (np.isfinite(ceiling) and ceiling > floor):
        raise SynthesisError(f"pitch_ceiling={ceiling!r} must be > pitch_floor={floor!r}")


def _nearest_frames(
    values: np.ndarray, first_time: float, step: float, times: np.ndarray
) -> np.ndarray:
    """Sample frames (``first_time + j * step``) at ``times``, nearest frame; 0 outside them.

    Pitch is not interpolated: mixing a voiced frame with an unvoiced 0 would invent a pitch.
    """
    out = np.zeros(times.size)
    index = np.rint((times - first_time) / step).astype(np.int64)
    inside = (index >= 0) & (index < values.size)
    out[inside] = values[index[inside]]
    return out
