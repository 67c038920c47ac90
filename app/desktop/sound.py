"""The session's sound: the agent's output stream, the microphone, and the playback clock.

The output stream is opened once, at the setup screen, and kept open (an idle sink swallows the
first few hundred milliseconds of a new stream). The animation's clock is the playback position
of the sound the agent is making: the stream's own clock minus the time its first sample
reached the converter. A device that fails to open is reported on the setup screen, and the
session goes on without it: silent performances on the wall clock, the experimenter's react
key instead of the microphone. Without a microphone, a recorded participant can tell the riddle
instead (:meth:`Sound.tell`): the recording plays to the room and is heard, paced by its own
playback, through a :class:`RecordedMicrophone`.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from typing import Any, Literal

import numpy as np

from app.render.clock import Clock
from experiment.audio_io import AudioInput, AudioOutput
from experiment.errors import ExperimentError
from experiment.listener import SAMPLE_RATE

START_TIMEOUT_S = 2.0
"""After this long without the device starting a sound, the wall clock takes over."""


def device_names(kind: Literal["input", "output"]) -> list[str]:
    """Names of the sound devices that can ``kind`` (empty without PortAudio)."""
    try:
        import sounddevice as sd

        devices = sd.query_devices()
    except (OSError, ImportError):
        return []
    key = f"max_{kind}_channels"
    return [str(d["name"]) for d in devices if d[key] > 0]


def check_tone(sample_rate: int, *, seconds: float = 0.6) -> np.ndarray:
    """Two soft rising notes [shape=(n,)], for the setup screen's sound check."""
    times = np.arange(round(seconds * sample_rate)) / sample_rate
    pitch = np.where(times < seconds / 2, 523.25, 659.25)
    envelope = np.sin(np.pi * ((times % (seconds / 2)) / (seconds / 2))) ** 2
    return (0.3 * envelope * np.sin(2 * np.pi * pitch * times)).astype(np.float32)


class RecordedMicrophone:
    """A recording heard as if the microphone picked it up, at the pace of ``clock``.

    Same interface as :class:`experiment.audio_io.AudioInput`: :meth:`frames` gives the frames
    whose end ``clock`` has passed and not given before; after the recording, a quiet room.

    Parameters
    ----------
    pcm : bytes
        16 kHz little-endian int16 mono, the listener's format.
    frame_ms : int
        Length of the frames given.
    clock : Clock
        Seconds of the recording heard so far (its playback position, so the listener hears
        what the room hears when it hears it).
    """

    def __init__(self, pcm: bytes, *, frame_ms: int, clock: Clock) -> None:
        self.frame_samples = SAMPLE_RATE * frame_ms // 1000
        self._frame_s = frame_ms / 1000.0
        self._pcm, self._clock = pcm, clock
        self._given = 0
        self._silence = bytes(self.frame_samples * 2)

    def _due(self) -> int:
        return max(0, int(self._clock.now() / self._frame_s) - self._given)

    def _frame(self, index: int) -> bytes:
        size = self.frame_samples * 2
        frame = self._pcm[index * size : (index + 1) * size]
        return frame if len(frame) == size else self._silence

    def frames(self, *, timeout: float = 1.0) -> Iterator[bytes]:
        """The frames due now (waiting up to ``timeout`` s for the first one)."""
        deadline = time.monotonic() + timeout
        while self._due() == 0 and time.monotonic() < deadline:
            time.sleep(self._frame_s / 3)
        for _ in range(self._due()):
            yield self._frame(self._given)
            self._given += 1

    def drain(self) -> int:
        """Drop the frames due so far; returns how many."""
        due = self._due()
        self._given += due
        return due

    def close(self) -> None:
        """Nothing to release (the interface of a real microphone)."""


class PlaybackClock:
    """:meth:`Sound.position` as a :class:`~app.render.clock.Clock`: the animation's time is
    the playback position of the sound the agent is making."""

    def __init__(self, sound: Sound) -> None:
        self._sound = sound

    def now(self) -> float:
        return self._sound.position()


class Sound:
    """Output and microphone streams, reopened when the experimenter picks other devices.

    :attr:`clock` is the playback position as a :class:`~app.render.clock.Clock`.

    Parameters
    ----------
    output_device, input_device : str
        Part of a device name; empty for the system default.
    sample_rate : int
        The output stream's rate; sounds must be given at this rate.
    frame_ms : int
        Length of the microphone frames the listener takes.
    """

    def __init__(
        self, output_device: str = "", input_device: str = "", *, sample_rate: int, frame_ms: int
    ) -> None:
        self.sample_rate = sample_rate
        self.frame_ms = frame_ms
        self.output: AudioOutput | None = None
        self.microphone: AudioInput | RecordedMicrophone | None = None
        self.output_error = self.input_error = ""
        self.output_device, self.input_device = output_device, input_device
        self.level_dbfs = -120.0
        self._duration = 0.0
        self._played_at = 0.0
        self._telling = False
        self.clock: Clock = PlaybackClock(self)
        self.open_output(output_device)
        self.open_input(input_device)

    def open_output(self, device: str) -> None:
        if self.output is not None:
            self.output.close()
        self.output, self.output_device, self.output_error = None, device, ""
        try:
            self.output = AudioOutput(device, sample_rate=self.sample_rate)
        except _audio_errors() as error:
            self.output_error = f"no sound output ({_reason(error)}): the agent will be silent"

    def open_input(self, device: str) -> None:
        if self.microphone is not None:
            self.microphone.close()
        self.microphone, self.input_device, self.input_error = None, device, ""
        try:
            self.microphone = AudioInput(device, frame_ms=self.frame_ms)
        except _audio_errors() as error:
            self.input_error = (
                f"no microphone ({_reason(error)}): react with the experimenter's key"
            )

    def play(self, samples: np.ndarray | None) -> None:
        """Start a sound now (None: a silent performance, timed by the wall clock)."""
        self._telling = False
        self._played_at = time.monotonic()
        self._duration = 0.0 if samples is None else len(samples) / self.sample_rate
        if samples is not None and self.output is not None:
            self.output.play(samples)

    def position(self) -> float:
        """Seconds of the current sound heard so far (the performance's clock)."""
        wall = time.monotonic() - self._played_at
        output = self.output
        if output is None or self._duration == 0.0:
            return wall
        heard = output.position()
        if heard is None:
            return wall - START_TIMEOUT_S if wall > START_TIMEOUT_S else 0.0
        return heard

    @property
    def agent_playing(self) -> bool:
        """The agent's sound is playing or still echoing (the listener ignores the room)."""
        return self.output is not None and self.output.playing and not self._telling

    def tell(self, samples: np.ndarray, pcm: bytes) -> None:
        """Without a microphone: a recorded participant speaks to the room and is heard.

        Parameters
        ----------
        samples : np.ndarray [shape=(n,)]
            The recording at :attr:`sample_rate`, played through the output.
        pcm : bytes
            The same recording as 16 kHz int16, fed to the listener at the pace of its playback
            (it is the participant's voice, not the agent's: :attr:`agent_playing` stays False).
        """
        self.play(samples)
        self._telling = True
        self.microphone = RecordedMicrophone(pcm, frame_ms=self.frame_ms, clock=self.clock)

    def stop_telling(self) -> None:
        """Back to no microphone after :meth:`tell` (the agent's next sound replaces the tail)."""
        if isinstance(self.microphone, RecordedMicrophone):
            self.microphone = None
        self._telling = False

    def microphone_frames(self) -> list[bytes]:
        """The frames recorded since the last call (never waits); updates :attr:`level_dbfs`."""
        if self.microphone is None:
            return []
        frames = list(self.microphone.frames(timeout=0.0))
        if frames:
            pcm = np.frombuffer(b"".join(frames), dtype="<i2").astype(np.float64) / 32768.0
            rms = float(np.sqrt(np.mean(pcm**2)))
            self.level_dbfs = 20 * np.log10(max(rms, 1e-6))
        return frames

    def close(self) -> None:
        for stream in (self.output, self.microphone):
            if stream is not None:
                stream.close()
        self.output = self.microphone = None


def _audio_errors() -> tuple[type[BaseException], ...]:
    """What opening a stream raises when the device is missing or busy."""
    try:
        import sounddevice as sd
    except OSError:
        return (ExperimentError, OSError)
    return (ExperimentError, OSError, sd.PortAudioError)


def _reason(error: Any) -> str:
    return " ".join(str(error).split()) or type(error).__name__
