"""The listening condition end to end through real sound devices, and its latency.

A "participant" output stream plays a told riddle into the sound server; the microphone stream
records it back (on the test machine: the null sink's monitor) and feeds the live
:class:`~experiment.listener.Listener`; when it fires, the agent's output stream, open all along,
plays the reaction, which the microphone records too. Both the riddle and the reaction are then
found in the one recording by cross-correlation, so the answer's true end and the reaction's
first sample are measured on the same clock: the microphone's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from experiment.audio_io import AudioInput, AudioOutput
from experiment.config import ListenerConfig
from experiment.listener import SAMPLE_RATE, Listener, Trigger, to_listener_pcm


@dataclass(frozen=True, slots=True)
class LoopbackResult:
    """Times in seconds on the microphone recording's clock (0 = its first sample).

    Attributes
    ----------
    trigger : Trigger or None
        What the live listener did.
    answer_end_s : float
        Where the answer truly ends in the recording.
    reaction_start_s : float or None
        Where the reaction's first sample arrived (None if it never did).
    recording : np.ndarray [shape=(n,)]
        What the microphone heard, float at 16 kHz.
    segments : tuple of (float, float)
        The speech the live listener heard.
    overflows : int
        Microphone blocks the sound server reported as overflowed (audio lost).
    """

    trigger: Trigger | None
    answer_end_s: float
    reaction_start_s: float | None
    recording: np.ndarray
    segments: tuple[tuple[float, float], ...] = ()
    overflows: int = 0

    @property
    def trigger_latency_s(self) -> float | None:
        return None if self.trigger is None else self.trigger.time_s - self.answer_end_s

    @property
    def reaction_latency_s(self) -> float | None:
        if self.reaction_start_s is None:
            return None
        return self.reaction_start_s - self.answer_end_s


def run_loopback(
    telling: np.ndarray,
    answer_s: tuple[float, float],
    reaction: np.ndarray,
    *,
    config: ListenerConfig,
    device: str = "",
    sample_rate: int = 48000,
    tail_s: float = 1.0,
) -> LoopbackResult:
    """Play ``telling`` as the participant, listen live, react with ``reaction``; measure.

    Parameters
    ----------
    telling : np.ndarray [shape=(n,)]
        The told riddle at ``sample_rate``.
    answer_s : (float, float)
        Where its answer truly starts and ends in ``telling`` (s). The answer itself is located
        in the recording, so a playback hiccup earlier in the riddle does not shift the figure.
    reaction : np.ndarray [shape=(m,)]
        The agent's reaction sound at ``sample_rate``; it should start with sound, not silence.
    tail_s : float
        How long to keep recording after the trigger (the reaction's onset must fall in it).
    """
    recording, listener, overflows = _record(
        telling, reaction, config=config, device=device, sample_rate=sample_rate, tail_s=tail_s
    )
    return _measure(
        recording, listener, telling, answer_s, reaction, sample_rate=sample_rate,
        overflows=overflows,
    )  # fmt: skip


def _record(
    telling: np.ndarray,
    reaction: np.ndarray,
    *,
    config: ListenerConfig,
    device: str,
    sample_rate: int,
    tail_s: float,
) -> tuple[np.ndarray, Listener, int]:
    """Play ``telling``, listen live and play ``reaction`` on the trigger.

    Returns what the microphone heard (float at 16 kHz), the listener that heard it and the
    number of overflowed microphone blocks.
    """
    microphone = AudioInput(device, frame_ms=config.frame_ms)
    person = AudioOutput(device, sample_rate=sample_rate)
    agent = AudioOutput(device, sample_rate=sample_rate)
    listener = Listener(config)
    frames: list[bytes] = []
    try:
        _prime(person, agent, microphone, sample_rate)
        person.play(telling)
        limit = len(telling) / sample_rate + config.timeout_s
        for frame in microphone.frames(timeout=2.0):
            frames.append(frame)
            fired = listener.feed(frame, agent_playing=agent.playing)
            if fired is not None:
                agent.play(reaction)
            heard = len(frames) * listener.frame_s
            trigger = listener.trigger
            if heard > limit or (trigger is not None and heard > trigger.time_s + tail_s):
                break
    finally:
        for stream in (microphone, person, agent):
            stream.close()
    recording = np.frombuffer(b"".join(frames), dtype="<i2").astype(np.float64) / 32768.0
    return recording, listener, microphone.overflows


def _measure(
    recording: np.ndarray,
    listener: Listener,
    telling: np.ndarray,
    answer_s: tuple[float, float],
    reaction: np.ndarray,
    *,
    sample_rate: int,
    overflows: int,
) -> LoopbackResult:
    """Find the answer's true end and the reaction's first sample in ``recording``."""
    start_s, end_s = answer_s
    answer = to_float16k(
        telling[round(start_s * sample_rate) : round(end_s * sample_rate)], sample_rate
    )
    answer_end = _locate(recording, answer, after=0.0) + (end_s - start_s)
    start = None
    if listener.trigger is not None:
        start = _locate(
            recording, to_float16k(reaction, sample_rate), after=listener.trigger.time_s
        )
    return LoopbackResult(
        listener.trigger, answer_end, start, recording, listener.segments, overflows
    )


def _prime(person: AudioOutput, agent: AudioOutput, microphone: AudioInput, rate: int) -> None:
    """Wake the sound server's streams with silence, then forget what the microphone heard.

    The first few hundred milliseconds played on an idle sink are lost; a measurement must not
    start inside them.
    """
    for stream in (person, agent):
        stream.play(np.zeros(rate // 2))
    for stream in (person, agent):
        stream.wait(timeout=2.0)
    microphone.drain()


def to_float16k(samples: np.ndarray, sample_rate: float) -> np.ndarray:
    """Samples at any rate → float samples at 16 kHz (the microphone's rate)."""
    pcm = to_listener_pcm(samples, sample_rate)
    return np.frombuffer(pcm, dtype="<i2").astype(np.float64) / 32768.0


def _locate(recording: np.ndarray, sound: np.ndarray, *, after: float) -> float:
    """Where (s) ``sound`` starts in ``recording``, searching from ``after`` (cross-correlation)."""
    from scipy.signal import correlate

    begin = max(0, round(after * SAMPLE_RATE))
    window = recording[begin:]
    if len(window) < len(sound) // 4 or not np.any(sound):
        return float("nan")
    score = correlate(window, sound, mode="full", method="fft")[len(sound) - 1 :]
    return (begin + int(np.argmax(score))) / SAMPLE_RATE
