"""Reading and writing sound files (the edge of the package: the only file I/O for audio)."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path
from typing import Literal

import numpy as np
from scipy.io import wavfile

from synthesis.errors import SynthesisError


def read_audio(path: str | Path) -> tuple[np.ndarray, float]:
    """Read a WAV, FLAC or any format Praat reads, mixed down to mono.

    Returns
    -------
    samples : np.ndarray [shape=(n,)]
        Float samples in [-1, 1].
    sample_rate : float
    """
    import parselmouth

    path = Path(path)
    if not path.is_file():
        raise SynthesisError(f"{path}: no such audio file")
    try:
        sound = parselmouth.Sound(str(path))
    except parselmouth.PraatError as error:
        reason = " ".join(str(error).split())
        raise SynthesisError(f"{path}: not a readable sound file ({reason[:120]})") from None
    if sound.n_channels > 1:
        sound = sound.convert_to_mono()
    samples = np.asarray(sound.values[0], dtype=np.float64)
    if samples.size == 0:
        raise SynthesisError(f"{path}: the sound file holds no samples")
    return samples, float(sound.sampling_frequency)


def write_wav(
    path: str | Path,
    samples: np.ndarray,
    sample_rate: int,
    *,
    sample_format: Literal["int16", "float32"] = "int16",
) -> None:
    """Write mono float samples in [-1, 1] as 16-bit PCM WAV (clipping anything beyond).

    ``sample_format="float32"`` writes 32-bit float samples instead, unchanged: a recording
    read from a 16-bit file passes through exactly.
    """
    samples = np.asarray(samples, dtype=np.float64)
    if samples.ndim != 1:
        raise SynthesisError(f"write_wav expects mono samples, got shape {samples.shape}")
    if sample_format == "float32":
        wavfile.write(str(path), int(sample_rate), samples.astype(np.float32))
        return
    pcm = np.round(np.clip(samples, -1.0, 1.0) * 32767.0).astype(np.int16)
    wavfile.write(str(path), int(sample_rate), pcm)


def resample(
    samples: np.ndarray, rate: int, target: int, *, dtype: type[np.floating] = np.float32
) -> np.ndarray:
    """Mono float samples from ``rate`` to ``target`` Hz [shape=(n',)] (polyphase filter).

    The one resampler of laughlab: sounds for the speakers, speech for the listener,
    recordings for analysis. Returns samples of ``dtype`` (float32 for sound devices, float64
    where more processing follows) clipped to [-1, 1]; the samples themselves when the rates
    agree.
    """
    from scipy.signal import resample_poly

    if rate == target:
        return np.asarray(samples, dtype=dtype)
    ratio = Fraction(int(target), int(rate)).limit_denominator(1000)
    resampled = resample_poly(
        np.asarray(samples, dtype=np.float64), ratio.numerator, ratio.denominator
    )
    return np.clip(resampled, -1.0, 1.0).astype(dtype)
