"""Fixtures for the desktop program's tests: a private Xvfb display for window tests."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import ExitStack

import pytest


@pytest.fixture(scope="session")
def xvfb_display() -> Iterator[str]:
    """A running ``Xvfb :N -screen 0 1280x720x24 +extension GLX``; yields ``":N"``."""
    from app.benchmarks.display import virtual_display
    from app.errors import CommandError

    with ExitStack() as stack:
        try:
            display = stack.enter_context(virtual_display())
        except CommandError as error:
            pytest.skip(str(error))
        yield display


@pytest.fixture
def display(xvfb_display: str, monkeypatch: pytest.MonkeyPatch) -> str:
    """DISPLAY set to the private Xvfb for this test."""
    monkeypatch.setenv("DISPLAY", xvfb_display)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert os.environ["DISPLAY"] == xvfb_display
    return xvfb_display
