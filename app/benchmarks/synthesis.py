"""Synthesis benchmarks: real-time factor of the full realizer, first-frame and per-frame cost.

- ``synth_realtime_factor``: seconds of full multimodal animation (25 fps, Viterbi, with idle
  and Duchenne layers) per second of compute, on 10 s laughs, BLAS limited to one thread
  (``_greedy``: with the paper's greedy segment choice);
- ``synth_first_frame_ms``: from a laugh request to the first frame of the live stream;
- ``stream_frame_us_p99``: 99th percentile of the per-frame cost of the live stream with its
  default (the paper's greedy segment choice); ``_viterbi`` variants: the same with the exact
  online Viterbi choice;
- ``voice_realtime_factor_16k`` / ``_44k``: seconds of laughter sound per second of compute.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from synthesis.model import LaughRequest, Phoneme


def ten_second_laughs(count: int, *, seed: int = 0) -> list[LaughRequest]:
    """Laughs of 10 s drawn from the simulated corpus's grammar, with the voice's prosody."""
    from synthesis.corpus.grammar import CallSampler, episode_phonemes, subject_style
    from synthesis.voice import with_prosody

    rng = np.random.default_rng(seed)
    style, calls = subject_style(rng), CallSampler(rng)
    laughs = []
    for _ in range(count):
        phonemes: list[Phoneme] = []
        while sum(p.duration for p in phonemes) < 10.0:
            phonemes.extend(episode_phonemes(rng, style, calls))
        while sum(p.duration for p in phonemes) > 10.0:
            excess = sum(p.duration for p in phonemes) - 10.0
            last = phonemes.pop()
            if last.duration > excess + 1e-6:
                phonemes.append(Phoneme(last.label, last.duration - excess))
        laughs.append(with_prosody(LaughRequest(tuple(phonemes), intensity=0.8)))
    return laughs


def run(quick: bool) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits

    from synthesis.bundle import default_model
    from synthesis.realize import realize
    from synthesis.stream import LaughStream

    model = default_model()
    laughs = ten_second_laughs(3 if quick else 10)
    model.headbrow.prepare_joins()  # as a live agent does when it loads its model
    realize(laughs[0], model)  # warm caches and imports
    factors: list[float] = []
    greedy_factors: list[float] = []
    first_frames: dict[str, list[float]] = {"viterbi": [], "greedy": []}
    frame_costs: dict[str, list[float]] = {"viterbi": [], "greedy": []}
    with threadpool_limits(limits=1):
        for laugh in laughs:
            started = time.perf_counter()
            animation = realize(laugh, model, fps=25.0, selection="viterbi")
            factors.append(animation.duration / (time.perf_counter() - started))
            started = time.perf_counter()
            animation = realize(laugh, model, fps=25.0, selection="greedy")
            greedy_factors.append(animation.duration / (time.perf_counter() - started))
            for selection in ("viterbi", "greedy"):
                started = time.perf_counter()
                stream = LaughStream(laugh, model, fps=25.0, selection=selection)
                stream.next_frame()
                first_frames[selection].append((time.perf_counter() - started) * 1000.0)
                while not stream.done:
                    tick = time.perf_counter()
                    stream.next_frame()
                    frame_costs[selection].append((time.perf_counter() - tick) * 1e6)
    from synthesis.voice import measure_speed

    repeats = 2 if quick else 5
    return {
        "voice_realtime_factor_16k": measure_speed(sample_rate=16000, repeats=repeats),
        "voice_realtime_factor_44k": measure_speed(sample_rate=44100, repeats=repeats),
        "synth_realtime_factor": statistics.median(factors),
        "synth_realtime_factor_greedy": statistics.median(greedy_factors),
        "synth_first_frame_ms": statistics.median(first_frames["greedy"]),
        "stream_frame_us_p99": float(np.percentile(frame_costs["greedy"], 99)),
        "synth_first_frame_ms_viterbi": statistics.median(first_frames["viterbi"]),
        "stream_frame_us_p99_viterbi": float(np.percentile(frame_costs["viterbi"], 99)),
        "repetitions": {
            "voice_realtime_factor_16k": repeats,
            "voice_realtime_factor_44k": repeats,
            "synth_realtime_factor": len(factors),
            "synth_realtime_factor_greedy": len(greedy_factors),
            "synth_first_frame_ms": len(first_frames["greedy"]),
            "stream_frame_us_p99": len(frame_costs["greedy"]),
            "synth_first_frame_ms_viterbi": len(first_frames["viterbi"]),
            "stream_frame_us_p99_viterbi": len(frame_costs["viterbi"]),
        },
    }
