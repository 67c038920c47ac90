"""The listener trigger: when has the participant finished telling the riddle?

Voice activity detection (webrtcvad) over 16 kHz frames of 10, 20 or 30 ms, smoothed: an
utterance starts when ``onset_frames`` of the last ``smoothing_frames`` frames are speech and
ends when none of them are. Utterances shorter than ``min_speech_s`` (a cough, a click) are
ignored. An utterance state machine follows the riddle::

    waiting ──speech──► question ──silence ≥ riddle_pause_s──► riddle_pause
       riddle_pause ──speech──► answer ──silence ≥ end_silence_s──► triggered

Gaps shorter than ``riddle_pause_s`` inside the question are hesitations and keep it going;
``timeout_s`` after listening began, or an experimenter's key, triggers in any state. Frames
played by the agent itself (``agent_playing=True``) never count as the participant's speech.

The same :class:`Listener` runs live (frames from the microphone) and over a recording
(:func:`listen_samples`, the ``laughlab listen`` command).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import webrtcvad

from experiment.config import ListenerConfig
from experiment.errors import ExperimentError

SAMPLE_RATE = 16000
"""Sample rate of the frames the listener takes (Hz)."""

Phase = Literal["waiting", "question", "riddle_pause", "answer", "triggered"]
TriggerReason = Literal["answer_end", "timeout", "experimenter"]


@dataclass(frozen=True, slots=True)
class Trigger:
    """When and why the listener fired.

    Attributes
    ----------
    time_s : float
        Stream time of the trigger (end of the frame that fired it), from the first frame fed.
    reason : str
        ``answer_end``, ``timeout`` or ``experimenter``.
    speech_end_s : float or None
        End of the last speech the listener heard before firing (None if it heard none).
    """

    time_s: float
    reason: TriggerReason
    speech_end_s: float | None


@dataclass(frozen=True, slots=True)
class ListenResult:
    """What the listener found in a whole recording: speech segments and the trigger."""

    segments: tuple[tuple[float, float], ...]
    trigger: Trigger | None

    def to_json_dict(self) -> dict[str, object]:
        """``{"segments": [[start_s, end_s], ...], "trigger_s": float | null}``."""
        return {
            "segments": [[round(a, 3), round(b, 3)] for a, b in self.segments],
            "trigger_s": None if self.trigger is None else round(self.trigger.time_s, 3),
        }


class Listener:
    """Incremental listener: feed it frames, it returns a :class:`Trigger` once, when it fires.

    Parameters
    ----------
    config : ListenerConfig
        VAD mode, frame length, smoothing and the utterance timing.
    """

    def __init__(self, config: ListenerConfig) -> None:
        self.config = config
        self.frame_s = config.frame_ms / 1000.0
        self.frame_bytes = SAMPLE_RATE * config.frame_ms // 1000 * 2
        self._vad = webrtcvad.Vad(config.vad_mode)
        self._ring = [False] * config.smoothing_frames
        self._ring_index = 0
        self._voiced_in_ring = 0
        self._frames = 0
        self._in_speech = False
        self._segment_start = 0.0
        self._last_voiced_end = 0.0
        self._heard_end: float | None = None
        self._segments: list[tuple[float, float]] = []
        self.phase: Phase = "waiting"
        self.trigger: Trigger | None = None

    @property
    def time_s(self) -> float:
        """Stream time: seconds of audio fed so far."""
        return self._frames * self.frame_s

    @property
    def segments(self) -> tuple[tuple[float, float], ...]:
        """Speech segments found so far (start, end) in seconds; an open one ends now."""
        if (
            self._in_speech
            and self._last_voiced_end - self._segment_start >= self.config.min_speech_s
        ):
            return (*self._segments, (self._segment_start, self._last_voiced_end))
        return tuple(self._segments)

    def feed(self, frame: bytes, *, agent_playing: bool = False) -> Trigger | None:
        """Take one frame of 16-bit mono PCM at 16 kHz; return the trigger the moment it fires.

        Parameters
        ----------
        frame : bytes
            Exactly ``frame_ms`` of little-endian int16 samples.
        agent_playing : bool
            The agent's own sound is playing: the frame is not the participant's speech.
        """
        if len(frame) != self.frame_bytes:
            raise ExperimentError(
                f"listener frames must be {self.frame_bytes} bytes of 16 kHz int16 ({len(frame)})"
            )
        voiced = not agent_playing and self._vad.is_speech(frame, SAMPLE_RATE)
        self._frames += 1
        self._smooth(voiced)
        if self.trigger is None:
            return self._advance()
        return None

    def react_now(self) -> Trigger:
        """The experimenter's key: fire now (or return the trigger that already fired)."""
        if self.trigger is None:
            self._fire("experimenter")
        assert self.trigger is not None
        return self.trigger

    def _smooth(self, voiced: bool) -> None:
        ring, index = self._ring, self._ring_index
        self._voiced_in_ring += int(voiced) - int(ring[index])
        ring[index] = voiced
        self._ring_index = (index + 1) % len(ring)
        now = self._frames * self.frame_s
        if voiced:
            self._last_voiced_end = now
        if not self._in_speech and self._voiced_in_ring >= self.config.onset_frames:
            self._in_speech = True
            self._segment_start = now - self._first_voiced_age() * self.frame_s
        elif self._in_speech and self._voiced_in_ring == 0:
            self._in_speech = False
            if self._last_voiced_end - self._segment_start >= self.config.min_speech_s:
                self._segments.append((self._segment_start, self._last_voiced_end))
                self._heard_end = self._last_voiced_end

    def _first_voiced_age(self) -> int:
        """How many frames ago (1 = the newest) the oldest voiced frame in the ring is."""
        size = len(self._ring)
        for age in range(size, 0, -1):
            if self._ring[(self._ring_index - age) % size]:
                return age
        return 1

    def _speaking(self) -> bool:
        """An utterance is under way and already long enough to count."""
        return self._in_speech and (
            self._last_voiced_end - self._segment_start >= self.config.min_speech_s
        )

    def _advance(self) -> Trigger | None:
        config, now = self.config, self.time_s
        silence = 0.0 if self._in_speech else now - self._last_voiced_end
        if now >= config.timeout_s:
            self._fire("timeout")
        elif self.phase in ("waiting", "riddle_pause") and self._speaking():
            self.phase = "question" if self.phase == "waiting" else "answer"
        elif self.phase == "question" and silence >= config.riddle_pause_s:
            self.phase = "riddle_pause"
        elif self.phase == "answer" and silence >= config.end_silence_s:
            self._fire("answer_end")
        return self.trigger

    def _fire(self, reason: TriggerReason) -> None:
        heard = self._last_voiced_end if self._speaking() else self._heard_end
        self.trigger = Trigger(time_s=self.time_s, reason=reason, speech_end_s=heard)
        self.phase = "triggered"


def to_listener_pcm(samples: np.ndarray, sample_rate: float) -> bytes:
    """Float samples in [-1, 1] at any rate → 16 kHz int16 bytes for the listener.

    Parameters
    ----------
    samples : np.ndarray [shape=(n,)]
    sample_rate : float
        Their rate in Hz (resampled by a polyphase filter when it is not 16 kHz).
    """
    from synthesis.audio import resample

    samples = resample(samples, round(sample_rate), SAMPLE_RATE, dtype=np.float64)
    return (np.clip(samples, -1.0, 1.0) * 32767.0).round().astype("<i2").tobytes()


def listen_pcm(pcm: bytes, config: ListenerConfig) -> ListenResult:
    """Run the listener over 16 kHz int16 bytes, frame by frame, as live (the tail is dropped)."""
    listener = Listener(config)
    size = listener.frame_bytes
    for start in range(0, len(pcm) - size + 1, size):
        listener.feed(pcm[start : start + size])
    return ListenResult(listener.segments, listener.trigger)


def listen_samples(samples: np.ndarray, sample_rate: float, config: ListenerConfig) -> ListenResult:
    """Run the listener over a recording (float samples at any rate)."""
    return listen_pcm(to_listener_pcm(samples, sample_rate), config)
