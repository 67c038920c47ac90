"""Listener timing: ``vad_frame_us``, ``trigger_latency_ms_*`` and ``reaction_latency_ms``.

- ``vad_frame_us``: the listener's cost per 30 ms frame (VAD, smoothing and utterance state),
  median over repeats of a pass over espeak-ng riddles.
- ``trigger_latency_ms_median`` / ``_max`` / ``_min``: the true end of the answer (last loud
  10 ms of the synthesized answer) to the trigger, over riddles told by several espeak-ng voices
  with pauses of 0.9–2 s, a hesitation in some questions and room noise; negative would mean
  the agent reacted before the answer ended.
- ``reaction_latency_ms``: end to end through a private PulseAudio null sink. One output stream
  plays the told riddle into the sink; the sink's monitor is recorded as the microphone and fed
  live to the listener; on the trigger a second output stream, open all along, plays the
  reaction laugh into the sink. The answer and the laugh are located in the one recording by
  cross-correlation, and the figure is the laugh's first sample minus the answer's true end,
  both on the microphone's clock. Median over runs; left out when PulseAudio cannot start here.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from experiment.config import StudyConfig
    from experiment.simulate import Telling

SEED = 20140505


def _tellings(count: int) -> tuple[list[Telling], StudyConfig]:
    from experiment.config import load_config
    from experiment.simulate import tell_riddle
    from experiment.speech import SpeechCache
    from synthesis.resources import ASSETS

    config = load_config(ASSETS / "studies" / "riddles-fr.toml")
    cache = SpeechCache(Path(tempfile.gettempdir()) / "laughlab-bench-speech")
    rng = np.random.default_rng(SEED)
    tellings = []
    for index in range(count):
        riddle = config.riddles[index % len(config.riddles)]
        voice = config.simulation.voices[index % len(config.simulation.voices)]
        tellings.append(
            tell_riddle(
                riddle,
                cache=cache,
                voice=voice,
                rate=int(rng.integers(140, 186)),
                pause_s=float(np.linspace(0.9, 2.0, count)[index]),
                hesitation_s=0.3 if index % 3 == 0 else 0.0,
                noise_dbfs=-55.0,
                rng=rng,
            )
        )
    return tellings, config


def _listener_figures(quick: bool) -> dict[str, Any]:
    from experiment.listener import Listener

    tellings, config = _tellings(8 if quick else 24)
    latencies, costs = [], []
    for telling in tellings:
        listener = Listener(config.listener)
        size, pcm = listener.frame_bytes, telling.pcm
        frames = [pcm[i : i + size] for i in range(0, len(pcm) - size + 1, size)]
        started = time.perf_counter()
        for frame in frames:
            listener.feed(frame)
        costs.append((time.perf_counter() - started) / len(frames) * 1e6)
        if listener.trigger is not None:
            latencies.append((listener.trigger.time_s - telling.answer_end_s) * 1000)
    return {
        "vad_frame_us": statistics.median(costs),
        "trigger_latency_ms_median": statistics.median(latencies),
        "trigger_latency_ms_max": max(latencies),
        "trigger_latency_ms_min": min(latencies),
        "repetitions": {
            "vad_frame_us": len(costs),
            **{f"trigger_latency_ms_{name}": len(latencies) for name in ("median", "max", "min")},
        },
    }


def _reaction_figure(quick: bool) -> dict[str, Any]:
    """``reaction_latency_ms`` measured in a child process that uses the private null sink."""
    from app.benchmarks.null_sink import private_null_sink
    from app.errors import CommandError

    runs = 2 if quick else 5
    code = f"from app.benchmarks.experiment import _through_sink; print(_through_sink({runs}))"
    try:
        with private_null_sink() as environment:
            done = subprocess.run(
                [sys.executable, "-c", code],
                stdout=subprocess.PIPE,
                text=True,
                timeout=600,
                check=True,
                env={**os.environ, **environment},
            )
    except (CommandError, OSError, subprocess.SubprocessError) as error:
        print(f"bench: reaction_latency_ms not measured: {error}", file=sys.stderr)
        return {}
    return {
        "reaction_latency_ms": float(done.stdout.split()[-1]),
        "repetitions": {"reaction_latency_ms": runs},
    }


def _through_sink(runs: int) -> float:
    """The median reaction latency (ms) over ``runs`` tellings, in a process whose environment
    points at a running null sink."""
    from experiment.loopback import run_loopback
    from synthesis.audio import resample
    from synthesis.io import read_request
    from synthesis.resources import ASSETS
    from synthesis.voice import synthesize_laugh

    tellings, config = _tellings(runs)
    laugh = synthesize_laugh(
        read_request(ASSETS / "laughs" / "reaction-short.json"), sample_rate=48000
    )
    figures = []
    for telling in tellings:
        samples = np.frombuffer(telling.pcm, dtype="<i2").astype(np.float64) / 32768.0
        at_48k = resample(samples, 16000, 48000, dtype=np.float64)
        result = run_loopback(
            at_48k,
            (telling.answer_start_s, telling.answer_end_s),
            laugh,
            config=config.listener,
            device="pulse",
        )
        reason = result.trigger.reason if result.trigger else "none"
        print(
            f"bench: through the null sink: trigger ({reason}) {result.trigger_latency_s:.3f} s,"
            f" reaction {result.reaction_latency_s:.3f} s after the answer"
            f" (answer end {result.answer_end_s:.2f} s, speech heard {result.segments},"
            f" {result.overflows} overflows)",
            file=sys.stderr,
        )
        if result.reaction_latency_s is not None:
            figures.append(result.reaction_latency_s * 1000)
    return statistics.median(figures)


def run(quick: bool) -> dict[str, Any]:
    listener, reaction = _listener_figures(quick), _reaction_figure(quick)
    repetitions = {**listener.pop("repetitions"), **reaction.pop("repetitions", {})}
    return {**listener, **reaction, "repetitions": repetitions}
