"""Frame features of a laugh recording for transcription, at the prosody's 100 frames/s.

Frame ``i`` describes time ``i / 100`` s, the clock of :mod:`synthesis.prosody`. Every feature
is chosen to survive what real recordings do to a laugh: levels are relative to the recording's
own loud frames and noise floor (gain and microphone distance drop out), pitch is relative to
the recording's median voiced pitch (the register of the voice drops out), spectral shape is
taken after the frame's level is removed (cepstra without c0). Columns, in
:data:`FEATURE_NAMES` order:

``level_db``, ``above_floor_db``, ``level_context``
    Praat's intensity (dB) below the recording's 95th percentile, above its 5th percentile
    (the noise floor), and its mean over ±50 ms.
``frame_level_db``, ``level_ahead``, ``level_behind``
    The level of the 25 ms frame itself below its 95th percentile (Praat's intensity window
    is 32 ms and lags a sound's end), its change over the next 30 ms and the last 30 ms: a
    call's decay into silence looks like what it is.
``voiced``, ``voicing_context``, ``log_pitch``
    Praat's voicing decision, its share over ±50 ms, and log2 of F0 over the median voiced F0.
``periodicity_db``
    Harmonics-to-noise ratio from the normalized autocorrelation peak r at lags of 1-13 ms
    (75-1000 Hz): ``10 log10(r / (1 - r))``, as Praat defines HNR (computed here on the
    spectrum of each frame; Praat's own ``To Harmonicity`` is 30 times slower).
``log_f1``, ``log_f2``
    Praat's Burg formants (on an 11 kHz copy, as Burg analyses anyway), log2 of their ratio to
    the recording's median (a longer vocal tract lowers every formant alike).
``mfcc_1`` ... ``mfcc_12``, ``flatness``, ``centroid_khz``, ``high_band_db``, ``zero_crossings``
    Mel cepstrum (24 bands to 8 kHz), spectral flatness, centroid, energy above 3 kHz against
    below, and the zero-crossing rate; each minus its mean over the recording's frames within
    35 dB of its loud ones (a microphone's or a room's colour drops out).
"""

from __future__ import annotations

from functools import cache

import numpy as np
from threadpoolctl import threadpool_limits

from synthesis.audio import resample
from synthesis.errors import SynthesisError
from synthesis.model import PROSODY_RATE, Prosody

ANALYSIS_RATE = 16000
"""Every recording is analysed at this rate (resampled first), so features mean one thing."""

FEATURE_NAMES: tuple[str, ...] = (
    "level_db",
    "above_floor_db",
    "level_context",
    "frame_level_db",
    "level_ahead",
    "level_behind",
    "voiced",
    "voicing_context",
    "log_pitch",
    "periodicity_db",
    "log_f1",
    "log_f2",
    *(f"mfcc_{i}" for i in range(1, 13)),
    "flatness",
    "centroid_khz",
    "high_band_db",
    "zero_crossings",
)

_HOP = ANALYSIS_RATE // int(PROSODY_RATE)
_WINDOW = 400  # 25 ms
_FFT = 512
_MEL_BANDS = 24
_CONTEXT = 5  # frames each side (50 ms)
_STEP = 3  # frames ahead and behind for the level's change (30 ms)
_FORMANT_STEP = 0.02  # s: formants move slowly; every other frame halves their cost
_FLOOR_DB = -80.0


def frame_features(samples: np.ndarray, sample_rate: float, prosody: Prosody) -> np.ndarray:
    """The features of a recording at its prosody's frames.

    Parameters
    ----------
    samples : np.ndarray [shape=(n,)]
        Mono samples in [-1, 1], any rate (DC offset removed here).
    sample_rate : float
    prosody : Prosody
        Praat's prosody of the same samples (:func:`synthesis.prosody.extract_prosody`), at
        100 frames/s.

    Returns
    -------
    np.ndarray [shape=(T, len(FEATURE_NAMES))]
        ``T = prosody.n_frames``; finite everywhere.
    """
    if prosody.rate != PROSODY_RATE:
        raise SynthesisError(f"prosody rate={prosody.rate!r} must be {PROSODY_RATE:g}")
    # Small matrices: one BLAS thread is 10-40 times faster than several fighting over cores.
    with threadpool_limits(limits=1, user_api="blas"):
        return _normalized(_feature_table(samples, sample_rate, prosody))


def _feature_table(samples: np.ndarray, sample_rate: float, prosody: Prosody) -> np.ndarray:
    audio = np.asarray(samples, dtype=np.float64)
    audio = audio - audio.mean()
    audio = resample(audio, round(sample_rate), ANALYSIS_RATE).astype(np.float64)
    n_frames = prosody.n_frames
    frames = _frames(audio, n_frames)
    power = np.abs(np.fft.rfft(frames * _hann(), n=_FFT, axis=1)) ** 2 + 1e-12
    columns = [
        *_level_features(prosody.energy, power),
        *_pitch_features(prosody.pitch),
        _periodicity(power),
        *_formants(audio, n_frames),
        *_spectral_features(power, frames),
    ]
    return np.nan_to_num(np.column_stack(columns), nan=0.0, posinf=0.0, neginf=0.0)


_PER_RECORDING = list(range(FEATURE_NAMES.index("mfcc_1"), len(FEATURE_NAMES)))
_ACTIVE_DB = -35.0


def _normalized(table: np.ndarray) -> np.ndarray:
    """Spectral columns minus their mean over the recording's sounding frames.

    What a microphone, a room or a vocal tract adds to every frame alike (a tilt, a
    resonance) drops out; what changes from frame to frame, which tells classes apart, stays.
    """
    active = table[:, 0] > _ACTIVE_DB
    if active.sum() >= 5:
        table[:, _PER_RECORDING] -= table[active][:, _PER_RECORDING].mean(axis=0)
    return table


@cache
def _hann() -> np.ndarray:
    return np.hanning(_WINDOW)


def _frames(audio: np.ndarray, n_frames: int) -> np.ndarray:
    """Windows of 25 ms centred on ``i / 100`` s [shape=(T, 400)], zero outside the sound."""
    half = _WINDOW // 2
    padded = np.zeros(n_frames * _HOP + _WINDOW)
    usable = audio[: padded.size - half]
    padded[half : half + usable.size] = usable
    view = np.lib.stride_tricks.sliding_window_view(padded, _WINDOW)[::_HOP]
    return np.array(view[:n_frames])


def _context_mean(values: np.ndarray) -> np.ndarray:
    kernel = np.ones(2 * _CONTEXT + 1) / (2 * _CONTEXT + 1)
    return np.convolve(np.pad(values, _CONTEXT, mode="edge"), kernel, mode="valid")


def _relative_db(decibels: np.ndarray) -> np.ndarray:
    loud = np.percentile(decibels, 95) if decibels.size else 0.0
    return np.clip(decibels - loud, _FLOOR_DB, 10.0)


def _level_features(energy: np.ndarray, power: np.ndarray) -> list[np.ndarray]:
    decibels = 20.0 * np.log10(np.maximum(energy, 1e-10))
    level = _relative_db(decibels)
    floor = np.percentile(decibels, 5) if decibels.size else 0.0
    above = np.clip(decibels - floor, 0.0, -_FLOOR_DB)
    frame_level = _relative_db(10.0 * np.log10(power.sum(axis=1)))
    padded = np.pad(frame_level, _STEP, mode="edge")
    ahead = padded[2 * _STEP :] - frame_level
    behind = frame_level - padded[: -2 * _STEP]
    return [level, above, _context_mean(level), frame_level, ahead, behind]


def _pitch_features(pitch: np.ndarray) -> list[np.ndarray]:
    voiced = (pitch > 0).astype(np.float64)
    reference = float(np.median(pitch[pitch > 0])) if voiced.any() else 1.0
    log_pitch = np.where(pitch > 0, np.log2(np.maximum(pitch, 1e-3) / reference), 0.0)
    return [voiced, _context_mean(voiced), log_pitch]


def _periodicity(power: np.ndarray) -> np.ndarray:
    autocorrelation = np.fft.irfft(power, n=_FFT, axis=1)
    lags = slice(ANALYSIS_RATE // 1000, ANALYSIS_RATE // 75 + 1)
    # Normalise by the window's own autocorrelation so a pure periodic frame reaches r = 1.
    window = np.fft.irfft(np.abs(np.fft.rfft(_hann(), n=_FFT)) ** 2, n=_FFT)
    normalized = autocorrelation[:, lags] / window[lags] * window[0]
    peak = np.max(normalized, axis=1) / np.maximum(autocorrelation[:, 0], 1e-12)
    peak = np.clip(peak, 1e-3, 1.0 - 1e-3)
    return np.clip(10.0 * np.log10(peak / (1.0 - peak)), -10.0, 30.0)


def _formants(audio: np.ndarray, n_frames: int) -> list[np.ndarray]:
    import parselmouth

    copy = resample(audio, ANALYSIS_RATE, 11000).astype(np.float64)
    times = np.arange(n_frames) / PROSODY_RATE
    try:
        formant = parselmouth.Sound(copy, sampling_frequency=11000.0).to_formant_burg(
            time_step=_FORMANT_STEP, max_number_of_formants=5, maximum_formant=5500.0
        )
    except parselmouth.PraatError:  # shorter than Burg's 50 ms window
        return [np.zeros(n_frames), np.zeros(n_frames)]
    out = []
    for number in (1, 2):
        matrix = parselmouth.praat.call(formant, "To Matrix", number)
        values = np.nan_to_num(np.asarray(matrix.values[0], dtype=np.float64), nan=0.0)
        index = np.clip(np.rint((times - formant.x1) / formant.dx).astype(np.int64), 0, None)
        inside = index < values.size
        column = np.zeros(n_frames)
        column[inside] = values[index[inside]]
        found = column > 0
        # Relative to the recording's median: a vocal tract's length scales every formant.
        reference = float(np.median(column[found])) if found.any() else 1.0
        out.append(np.where(found, np.log2(np.maximum(column, 1.0) / reference), 0.0))
    return out


@cache
def _mel_filters() -> np.ndarray:
    """Triangular mel filters [shape=(24, 257)] from 0 to 8 kHz."""
    mel = np.linspace(0.0, 2595.0 * np.log10(1.0 + 8000.0 / 700.0), _MEL_BANDS + 2)
    hertz = 700.0 * (10.0 ** (mel / 2595.0) - 1.0)
    bins = np.fft.rfftfreq(_FFT, 1.0 / ANALYSIS_RATE)
    filters = np.zeros((_MEL_BANDS, bins.size))
    for band in range(_MEL_BANDS):
        low, centre, high = hertz[band : band + 3]
        rising = (bins - low) / (centre - low)
        falling = (high - bins) / (high - centre)
        filters[band] = np.clip(np.minimum(rising, falling), 0.0, None)
    return filters


@cache
def _dct() -> np.ndarray:
    """Orthonormal DCT-II rows 1..12 over the mel bands [shape=(12, 24)]."""
    k = np.arange(1, 13)[:, None]
    n = np.arange(_MEL_BANDS)[None, :]
    return np.sqrt(2.0 / _MEL_BANDS) * np.cos(np.pi * k * (2 * n + 1) / (2 * _MEL_BANDS))


def _spectral_features(power: np.ndarray, frames: np.ndarray) -> list[np.ndarray]:
    log_mel = np.log(power @ _mel_filters().T + 1e-10)
    cepstra = log_mel @ _dct().T
    bins = np.fft.rfftfreq(_FFT, 1.0 / ANALYSIS_RATE)
    band = (bins >= 100.0) & (bins <= 7500.0)
    in_band = power[:, band]
    flatness = np.mean(np.log(in_band), axis=1) - np.log(np.mean(in_band, axis=1))
    centroid = (in_band @ bins[band]) / in_band.sum(axis=1) / 1000.0
    high = power[:, bins >= 3000.0].sum(axis=1)
    low = power[:, (bins >= 100.0) & (bins < 3000.0)].sum(axis=1)
    high_band = 10.0 * np.log10(high / low)
    signs = np.signbit(frames)
    crossings = np.mean(signs[:, 1:] != signs[:, :-1], axis=1)
    return [*cepstra.T, flatness, centroid, high_band, crossings]
