"""Shared fixtures: a seeded random generator and a private PulseAudio null sink."""

from __future__ import annotations

import subprocess
from collections.abc import Iterator

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20140505)


@pytest.fixture(scope="session")
def null_sink() -> Iterator[None]:
    """A private PulseAudio server with a null sink (its monitor is the default source).

    PortAudio lists devices when it starts, so sounddevice is re-initialised once the server
    is up (and again after it is gone).
    """
    from experiment.audio_io import refresh_devices
    from experiment.errors import ExperimentError
    from experiment.null_sink import NullSink

    sink = NullSink()
    try:
        sink.start()
    except (ExperimentError, OSError, subprocess.SubprocessError) as error:
        pytest.skip(f"no PulseAudio null sink here: {error}")
    try:
        refresh_devices()
        yield
    finally:
        sink.stop()
        refresh_devices()
