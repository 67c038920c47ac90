"""Reading and writing sound files (the edge of the package: the only file I/O for audio)."""

from __future__ import annotations

from pathlib import Path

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


def write_wav(path: str | Path, samples: np.ndarray, sample_rate: int) -> None:
    """Write mono float samples in [-1, 1] as 16-bit PCM WAV (clipping anything beyond)."""
    samples = np.asarray(samples, dtype=np.float64)
    if samples.ndim != 1:
        raise SynthesisError(f"write_wav expects mono samples, got shape {samples.shape}")
    pcm = np.round(np.clip(samples, -1.0, 1.0) * 32767.0).astype(np.int16)
    wavfile.write(str(path), int(sample_rate), pcm)
