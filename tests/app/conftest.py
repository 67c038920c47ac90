"""Fixtures for the desktop program's tests: a private Xvfb display for window tests."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from collections.abc import Iterator

import pytest


@pytest.fixture(scope="session")
def xvfb_display() -> Iterator[str]:
    """A running ``Xvfb :N -screen 0 1280x720x24 +extension GLX``; yields ``":N"``.

    Xvfb picks a free display number itself (``-displayfd``), so test runs side by side never
    share or steal each other's server.
    """
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (Debian package xvfb)")
    read_end, write_end = os.pipe()
    process = subprocess.Popen(
        [
            *("Xvfb", "-displayfd", str(write_end), "-screen", "0", "1280x720x24"),
            *("+extension", "GLX", "-nolisten", "tcp"),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        pass_fds=(write_end,),
    )
    os.close(write_end)
    number = _read_display_number(read_end, process)
    if number is None:
        process.kill()
        pytest.skip("Xvfb did not start")
    try:
        yield f":{number}"
    finally:
        process.terminate()
        process.wait(timeout=10)


def _read_display_number(read_end: int, process: subprocess.Popen[bytes]) -> int | None:
    """The number Xvfb writes once it accepts connections (None if it dies or takes > 10 s)."""
    import select

    text = b""
    deadline = time.monotonic() + 10
    try:
        while not text.endswith(b"\n") and time.monotonic() < deadline:
            ready, _, _ = select.select([read_end], [], [], 0.1)
            if ready:
                chunk = os.read(read_end, 16)
                if not chunk:
                    break
                text += chunk
            elif process.poll() is not None:
                break
    finally:
        os.close(read_end)
    return int(text) if text.strip().isdigit() else None


@pytest.fixture
def display(xvfb_display: str, monkeypatch: pytest.MonkeyPatch) -> str:
    """DISPLAY set to the private Xvfb for this test."""
    monkeypatch.setenv("DISPLAY", xvfb_display)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert os.environ["DISPLAY"] == xvfb_display
    return xvfb_display
