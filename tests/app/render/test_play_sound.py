"""``laughlab play`` with its sound: the audio clock drives the window and the laugh is heard.

The real console script plays the shipped demo laugh in a window on the private Xvfb, its sound
into the private PulseAudio null sink; ``parec`` records the sink's monitor meanwhile. The
recording must hold the whole laugh: its loudness envelope follows the envelope of the sound
``play`` synthesizes, without gaps (an output that underruns or stops early fails).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from app.render.inputs import load_playable
from synthesis.resources import ASSETS

LAUGHLAB = Path(sys.executable).parent / "laughlab"
RATE = 16000
HOP = RATE // 20
"""The envelope's step: 50 ms."""


def _envelope(samples: np.ndarray) -> np.ndarray:
    frames = samples[: len(samples) // HOP * HOP].reshape(-1, HOP)
    return np.sqrt(np.mean(frames**2, axis=1))


@pytest.mark.slow
@pytest.mark.usefixtures("null_sink")
def test_play_is_heard_whole_on_the_audio_clock(display: str, tmp_path: Path) -> None:
    if shutil.which("parec") is None:
        pytest.skip("parec is not installed (pulseaudio-utils)")
    request = ASSETS / "laughs" / "demo-laugh.json"
    raw = tmp_path / "monitor.raw"
    with raw.open("wb") as sink:  # a file, not a pipe: a full pipe would stall the recording
        record = subprocess.Popen(
            ["parec", "--raw", "--format=s16le", f"--rate={RATE}", "--channels=1",
             "--latency-msec=20", "--device=vsink.monitor"],
            stdout=sink,
        )  # fmt: skip
    try:
        deadline = time.monotonic() + 10.0
        while raw.stat().st_size == 0 and time.monotonic() < deadline:
            time.sleep(0.05)  # the monitor is live before the laugh starts
        played = subprocess.run(
            [str(LAUGHLAB), "play", str(request), "--size", "320x180"],
            capture_output=True, text=True, timeout=120, check=False,
            env={**os.environ, "DISPLAY": display},
        )  # fmt: skip
        time.sleep(0.3)
    finally:
        record.terminate()
        record.wait(timeout=10)
    heard = np.frombuffer(raw.read_bytes(), dtype="<i2") / 32768.0
    assert played.returncode == 0, played.stderr
    playable = load_playable(request, sample_rate=RATE)
    assert playable.sound is not None
    assert f"played {playable.animation.duration:.2f} s" in played.stdout
    drawn = int(played.stdout.split("(")[1].split()[0])
    assert drawn >= 25 * playable.animation.duration / 2  # the window kept drawing meanwhile

    expected, recorded = _envelope(playable.sound), _envelope(heard)
    assert len(recorded) > len(expected), "the recording is shorter than the laugh"
    with np.errstate(invalid="ignore"):  # silent stretches have no variance: NaN, skipped
        scores = [
            np.corrcoef(expected, recorded[lag : lag + len(expected)])[0, 1]
            for lag in range(len(recorded) - len(expected) + 1)
        ]
    lag = int(np.nanargmax(scores))
    # r is 0.88-0.99 here on a loaded 2-core machine; a laugh cut short or heard in pieces
    # (an output that stalls behind the render loop) scores far lower.
    assert scores[lag] > 0.75, f"the recording does not follow the laugh (r = {scores[lag]:.2f})"
    laugh = recorded[lag : lag + len(expected)]
    voiced = expected > 0.1 * expected.max()
    heard_share = np.mean(laugh[voiced] > 0.02 * expected.max())
    assert heard_share > 0.9, f"only {heard_share:.0%} of the laugh's voiced steps were heard"
