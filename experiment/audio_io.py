"""Sound devices through sounddevice: a microphone stream and an output stream, kept separate.

Full-duplex streams fail on the PulseAudio null sink used for testing, so input and output are
two streams. The output stream stays open for the whole session (the first few hundred ms played
on an idle sink are lost otherwise) and plays prepared buffers from its callback, which copies
samples and does nothing else. No microphone is not an error: :func:`open_microphone` says why
and the session falls back on the experimenter's react-now key.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Iterator
from typing import Any, Literal

import numpy as np

from experiment.errors import ExperimentError
from experiment.listener import SAMPLE_RATE


def _sounddevice() -> Any:
    try:
        import sounddevice
    except OSError as error:  # PortAudio itself missing
        raise ExperimentError(f"no audio library: {error} (Debian package libportaudio2)") from None
    return sounddevice


def refresh_devices() -> None:
    """Make PortAudio list the devices again (after a sound server has started)."""
    sd = _sounddevice()
    sd._terminate()
    sd._initialize()


def find_device(name: str, kind: Literal["input", "output"]) -> int:
    """The index of the first ``kind`` device whose name contains ``name`` (default if empty).

    Raises
    ------
    ExperimentError
        No such device; the message lists the devices there are.
    """
    sd = _sounddevice()
    channels = f"max_{kind}_channels"
    devices = [(i, d) for i, d in enumerate(sd.query_devices()) if d[channels] > 0]
    if not name:
        default = sd.default.device[0 if kind == "input" else 1]
        if default is not None and default >= 0 and any(i == default for i, _ in devices):
            return int(default)
        if devices:
            return int(devices[0][0])
        raise ExperimentError(f"no {kind} device on this machine")
    for index, device in devices:
        if name.lower() in device["name"].lower():
            return int(index)
    shown = ", ".join(repr(d["name"]) for _, d in devices) or "none"
    raise ExperimentError(f"no {kind} device named {name!r} (there are: {shown})")


class AudioOutput:
    """An output stream open for the session; :meth:`play` hands it a prepared sound.

    Parameters
    ----------
    device : str
        Part of the device's name; empty for the default.
    sample_rate : int
        Rate of the stream; sounds must be given at this rate.
    blocksize : int
        Frames per callback; 0 lets PortAudio choose (it varies them to fit the latency).
    latency : float
        Output buffering in seconds. Less answers sooner but underruns when the machine is
        busy; an underrun on the ALSA-to-PulseAudio path garbles the sound (heard as speech).
    echo_guard_s : float
        How long after its last sample has left the output buffer a sound still counts as
        playing: it is still on its way through the server and back into the microphone.
    """

    def __init__(
        self,
        device: str = "",
        *,
        sample_rate: int = 48000,
        blocksize: int = 0,
        latency: float = 0.1,
        echo_guard_s: float = 0.4,
    ) -> None:
        sd = _sounddevice()
        self.sample_rate = sample_rate
        self.echo_guard_s = echo_guard_s
        self._finished_at = 0.0
        self._lock = threading.Lock()
        self._sound = np.zeros(0, dtype=np.float32)
        self._index = 0
        self._finished = threading.Event()
        self._finished.set()
        self.started_dac_time: float | None = None
        self.stream = sd.OutputStream(
            samplerate=sample_rate,
            blocksize=blocksize,
            device=find_device(device, "output"),
            channels=1,
            dtype="float32",
            latency=latency,
            callback=self._callback,
        )
        self.stream.start()

    def _callback(self, outdata: np.ndarray, frames: int, timing: Any, status: Any) -> None:
        with self._lock:
            sound, index = self._sound, self._index
            count = min(frames, len(sound) - index)
            if count > 0:
                if index == 0:
                    self.started_dac_time = timing.outputBufferDacTime
                outdata[:count, 0] = sound[index : index + count]
                self._index = index + count
            outdata[max(count, 0) :, 0] = 0.0
            if count <= 0 and not self._finished.is_set():
                self._finished_at = time.monotonic()
                self._finished.set()

    def play(self, samples: np.ndarray) -> None:
        """Start playing mono float samples in [-1, 1] (at the stream's rate) now."""
        sound = np.ascontiguousarray(np.clip(samples, -1.0, 1.0), dtype=np.float32)
        with self._lock:
            self._sound, self._index = sound, 0
            self.started_dac_time = None
            self._finished.clear()

    def position(self) -> float | None:
        """Seconds of the current sound that have reached the converter, on the stream's own
        clock (None until its first sample has): the one playback clock of laughlab."""
        started = self.started_dac_time
        if started is None:
            return None
        return max(0.0, float(self.stream.time) - started)

    @property
    def playing(self) -> bool:
        """A sound is playing or just ended (the listener ignores the microphone meanwhile)."""
        if not self._finished.is_set():
            return True
        return time.monotonic() < self._finished_at + self.stream.latency + self.echo_guard_s

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the current sound has been played; False on timeout."""
        return self._finished.wait(timeout)

    def close(self) -> None:
        self.stream.stop()
        self.stream.close()


class AudioInput:
    """A microphone stream delivering the listener's frames (16 kHz, int16, ``frame_ms``)."""

    def __init__(self, device: str = "", *, frame_ms: int = 30) -> None:
        sd = _sounddevice()
        self.frame_samples = SAMPLE_RATE * frame_ms // 1000
        self._frames: queue.SimpleQueue[bytes] = queue.SimpleQueue()
        self.overflows = 0
        self.stream = sd.RawInputStream(
            samplerate=SAMPLE_RATE,
            blocksize=self.frame_samples,
            device=find_device(device, "input"),
            channels=1,
            dtype="int16",
            callback=self._callback,
        )
        self.stream.start()

    def _callback(self, indata: Any, frames: int, timing: Any, status: Any) -> None:
        if status.input_overflow:
            self.overflows += 1
        self._frames.put(bytes(indata))

    def frames(self, *, timeout: float = 1.0) -> Iterator[bytes]:
        """Frames as they arrive, ``frame_ms`` each; ends when none came for ``timeout`` s."""
        pending = b""
        size = self.frame_samples * 2
        while True:
            try:
                pending += self._frames.get(timeout=timeout)
            except queue.Empty:
                return
            while len(pending) >= size:
                yield pending[:size]
                pending = pending[size:]

    def drain(self) -> int:
        """Drop the frames that arrived so far; returns how many."""
        dropped = 0
        while True:
            try:
                self._frames.get_nowait()
            except queue.Empty:
                return dropped
            dropped += 1

    def close(self) -> None:
        self.stream.stop()
        self.stream.close()


def open_microphone(device: str = "", *, frame_ms: int = 30) -> tuple[AudioInput | None, str]:
    """The microphone, or None and a message saying why and that reactions will be manual."""
    sd = _sounddevice()
    try:
        return AudioInput(device, frame_ms=frame_ms), ""
    except ExperimentError as error:
        return None, f"{error}: the agent will react when the experimenter presses the react key"
    except sd.PortAudioError as error:
        return None, f"cannot open the microphone ({error}): react with the experimenter's key"
