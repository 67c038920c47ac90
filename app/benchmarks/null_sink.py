"""A private PulseAudio server with a null sink: a real audio path on machines without a card.

What is played to the sink ``vsink`` comes back on its monitor, the default source, so a
program can play a recorded riddle "into the room" and listen to it as its microphone. The
latency benchmark measures through it; the tests' ``null_sink`` fixture starts one too. The
server runs in its own runtime folder; this process's environment is left alone: a client finds
the server through the variables :func:`private_null_sink` yields (pass them to a child process,
or set them for the tests' process). PortAudio lists devices once when it starts, so a process
that set them after importing :mod:`sounddevice` calls
:func:`experiment.audio_io.refresh_devices`.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from app.errors import CommandError

SINK = "vsink"


@contextmanager
def private_null_sink(*, rate: int = 48000) -> Iterator[dict[str, str]]:
    """Run the server; yields the environment variables that point a client at it.

    Raises
    ------
    CommandError
        PulseAudio is not installed.
    subprocess.SubprocessError, OSError
        The server or ``pactl`` failed or took too long.
    """
    if shutil.which("pulseaudio") is None or shutil.which("pactl") is None:
        raise CommandError("PulseAudio is not installed (pulseaudio, pulseaudio-utils)")
    runtime = Path(tempfile.mkdtemp(prefix="laughlab-pulse-"))
    runtime.chmod(0o700)
    environment = {"XDG_RUNTIME_DIR": str(runtime)}
    pid: int | None = None
    try:
        pid = _start(rate, {**os.environ, **environment})
        yield environment
    finally:
        if pid is not None:
            _stop(pid)
        shutil.rmtree(runtime, ignore_errors=True)


def _start(rate: int, env: dict[str, str]) -> int:
    """Start the daemon with ``env``; its process id."""
    command = [
        "pulseaudio", "--daemonize=yes", "--exit-idle-time=-1", "--disallow-exit", "-n",
        "--load=module-native-protocol-unix",
        f"--load=module-null-sink sink_name={SINK} rate={rate}",
        "--load=module-always-sink",
    ]  # fmt: skip
    subprocess.run(command, env=env, check=True, capture_output=True, timeout=20)
    pid = int((Path(env["XDG_RUNTIME_DIR"]) / "pulse" / "pid").read_text().strip())
    try:
        for arguments in (["set-default-sink", SINK], ["set-default-source", f"{SINK}.monitor"]):
            subprocess.run(
                ["pactl", *arguments], env=env, check=True, capture_output=True, timeout=10
            )
    except BaseException:
        _stop(pid)
        raise
    return pid


def _stop(pid: int) -> None:
    """Terminate the daemon and wait (up to a second) for it to be gone."""
    try:
        os.kill(pid, signal.SIGTERM)
        for _ in range(50):
            os.kill(pid, 0)
            time.sleep(0.02)
    except ProcessLookupError:
        pass
