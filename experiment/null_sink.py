"""A private PulseAudio server with a null sink: a real audio path on machines without a card.

What is played to the sink ``vsink`` comes back on its monitor, the default source, so a
program can play a recorded riddle "into the room" and listen to it as its microphone. Used by
the tests and the latency benchmark; the server runs in its own runtime folder and is stopped
by :meth:`NullSink.stop`. PortAudio lists devices once when it starts: start the sink before
:mod:`sounddevice` is first imported, or call :func:`experiment.audio_io.refresh_devices`.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from experiment.errors import ExperimentError

SINK = "vsink"


class NullSink:
    """The server: :meth:`start` it (sets this process's ``XDG_RUNTIME_DIR``), :meth:`stop` it."""

    def __init__(self, *, rate: int = 48000) -> None:
        self.rate = rate
        self.runtime: Path | None = None
        self.pid: int | None = None
        self._previous: str | None = None

    def start(self) -> NullSink:
        if shutil.which("pulseaudio") is None or shutil.which("pactl") is None:
            raise ExperimentError("PulseAudio is not installed (pulseaudio, pulseaudio-utils)")
        self.runtime = Path(tempfile.mkdtemp(prefix="laughlab-pulse-"))
        self.runtime.chmod(0o700)
        env = {**os.environ, "XDG_RUNTIME_DIR": str(self.runtime)}
        command = [
            "pulseaudio", "--daemonize=yes", "--exit-idle-time=-1", "--disallow-exit", "-n",
            "--load=module-native-protocol-unix",
            f"--load=module-null-sink sink_name={SINK} rate={self.rate}",
            "--load=module-always-sink",
        ]  # fmt: skip
        subprocess.run(command, env=env, check=True, capture_output=True, timeout=20)
        for arguments in (["set-default-sink", SINK], ["set-default-source", f"{SINK}.monitor"]):
            subprocess.run(
                ["pactl", *arguments], env=env, check=True, capture_output=True, timeout=10
            )
        self.pid = int((self.runtime / "pulse" / "pid").read_text().strip())
        self._previous = os.environ.get("XDG_RUNTIME_DIR")
        os.environ["XDG_RUNTIME_DIR"] = str(self.runtime)
        return self

    def stop(self) -> None:
        """Stop the server, remove its folder and restore ``XDG_RUNTIME_DIR``."""
        if self.pid is not None:
            try:
                os.kill(self.pid, signal.SIGTERM)
                for _ in range(50):
                    os.kill(self.pid, 0)
                    time.sleep(0.02)
            except ProcessLookupError:
                pass
            self.pid = None
        if self._previous is None:
            os.environ.pop("XDG_RUNTIME_DIR", None)
        else:
            os.environ["XDG_RUNTIME_DIR"] = self._previous
        if self.runtime is not None:
            shutil.rmtree(self.runtime, ignore_errors=True)
            self.runtime = None
