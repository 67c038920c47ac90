"""A private virtual X display (Xvfb) for the window benchmarks on machines without one.

The tests' ``display`` fixture starts one too. Nothing here sets ``DISPLAY``: the caller hands
the display's name to the child process or the test that draws on it.
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import time
from collections.abc import Iterator
from contextlib import contextmanager

from app.errors import CommandError

ARGUMENTS = ("-screen", "0", "1280x720x24", "+extension", "GLX", "-nolisten", "tcp")


@contextmanager
def virtual_display(*, timeout_s: float = 10.0) -> Iterator[str]:
    """Run ``Xvfb`` on a display number it picks itself (``-displayfd``); yields ``":N"``.

    Picking the number in the server means runs side by side never share or steal a display.

    Raises
    ------
    CommandError
        Xvfb is not installed or did not start within ``timeout_s``.
    """
    if shutil.which("Xvfb") is None:
        raise CommandError("Xvfb is not installed (Debian package xvfb)")
    read_end, write_end = os.pipe()
    process = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), *ARGUMENTS],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        pass_fds=(write_end,),
    )
    os.close(write_end)
    try:
        number = _display_number(read_end, process, timeout_s)
        if number is None:
            raise CommandError(f"Xvfb did not start within {timeout_s:g} s")
        yield f":{number}"
    finally:
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()


def _display_number(
    read_end: int, process: subprocess.Popen[bytes], timeout_s: float
) -> int | None:
    """The number Xvfb writes once it accepts connections (None if it dies or is late)."""
    text = b""
    deadline = time.monotonic() + timeout_s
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
