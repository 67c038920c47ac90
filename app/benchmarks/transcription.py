"""Transcription benchmark: seconds of laugh recording transcribed per second of compute.

- ``transcribe_realtime_factor``: 10 s recordings (laughlab's voice, as the corpus records it:
  16 kHz with room noise) through :func:`synthesis.transcription.transcribe` with the shipped
  model's transcriber — Praat's pitch, intensity and formants, the spectral features and the
  semi-Markov decoding — BLAS limited to one thread; the median over the recordings.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

RECORDING_RATE = 16000


def run(quick: bool) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits

    from app.benchmarks.synthesis import ten_second_laughs
    from synthesis.bundle import default_model
    from synthesis.transcription import transcribe
    from synthesis.voice import synthesize_laugh

    transcriber = default_model().require_transcriber()
    rng = np.random.default_rng(0)
    recordings = []
    for seed, laugh in enumerate(ten_second_laughs(2 if quick else 5, seed=1)):
        sound = synthesize_laugh(laugh, sample_rate=RECORDING_RATE, seed=seed)
        recordings.append(sound + rng.normal(0.0, 2e-4, sound.size))
    transcribe(recordings[0], RECORDING_RATE, transcriber)  # warm imports and caches
    factors = []
    with threadpool_limits(limits=1):
        for samples in recordings:
            started = time.perf_counter()
            transcribe(samples, RECORDING_RATE, transcriber)
            factors.append(samples.size / RECORDING_RATE / (time.perf_counter() - started))
    return {
        "transcribe_realtime_factor": round(statistics.median(factors), 1),
        "repetitions": {"transcribe_realtime_factor": len(factors)},
    }
