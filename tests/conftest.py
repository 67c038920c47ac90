"""Shared fixtures: a seeded random generator and a private PulseAudio null sink."""

from __future__ import annotations

import subprocess
from collections.abc import Iterator
from contextlib import ExitStack

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20140505)


@pytest.fixture(scope="session")
def null_sink() -> Iterator[None]:
    """A private PulseAudio server with a null sink (its monitor is the default source).

    The test process's environment points at it for the rest of the session (restored after).
    PortAudio lists devices when it starts, so sounddevice is re-initialised once the server
    is up (and again after it is gone).
    """
    from app.benchmarks.null_sink import private_null_sink
    from app.errors import CommandError
    from experiment.audio_io import refresh_devices

    with ExitStack() as stack:
        stack.callback(refresh_devices)  # runs last: the server gone, the environment restored
        try:
            environment = stack.enter_context(private_null_sink())
        except (CommandError, OSError, subprocess.SubprocessError) as error:
            pytest.skip(f"no PulseAudio null sink here: {error}")
        patch = stack.enter_context(pytest.MonkeyPatch.context())
        for name, value in environment.items():
            patch.setenv(name, value)
        refresh_devices()
        yield
