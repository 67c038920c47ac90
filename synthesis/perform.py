"""One step from a laugh request to what is seen and heard: :func:`perform`.

Every part of laughlab that shows or plays a laugh — ``laughlab synth``, ``laugh-audio``,
``render``, ``play``, the desktop session and the demo — calls :func:`perform`. It fills the
prosody once (:func:`synthesis.voice.with_prosody`, the natural contour of ``seed`` for a
request without one), then realizes the motion and voices the sound from that same request,
so the lips always follow the sound.

A laugh **recording** (:class:`~synthesis.transcription.LaughRecording`) is performed the
same way, except that its sound is the recording itself, sample for sample (resampled only when
``sample_rate`` differs from the file's), and the motion follows the request transcribed from
it, which carries the recording's own Praat prosody.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synthesis.audio import resample
from synthesis.bundle import LaughModel
from synthesis.errors import SynthesisError
from synthesis.lipjaw.model import DEFAULT_SMOOTHER, Smoother
from synthesis.model import Animation, LaughRequest
from synthesis.realize import RealizeReport, SelectionMethod, realize_with_report
from synthesis.transcription.recording import LaughRecording
from synthesis.voice.contour import with_prosody
from synthesis.voice.render import synthesize_laugh
from synthesis.voice.voices import DEFAULT_VOICE, Room, VoiceName


@dataclass(frozen=True, slots=True)
class Performance:
    """A laugh as performed: the request with its prosody, the motion and the sound.

    Attributes
    ----------
    request : LaughRequest
        With the prosody both the lips and the voice follow.
    animation : Animation or None
        None when only the sound was asked for.
    sound : np.ndarray [shape=(n,)] or None
        Mono float32 samples at ``sample_rate`` (t = 0 at frame 0); None when only the motion
        was asked for.
    sample_rate : int
    report : RealizeReport or None
        How the motion was made (selection cost, timings).
    """

    request: LaughRequest
    animation: Animation | None
    sound: np.ndarray | None = field(repr=False)
    sample_rate: int
    report: RealizeReport | None = None

    def motion(self) -> Animation:
        """The animation; :class:`SynthesisError` if it was performed without a model."""
        if self.animation is None:
            raise SynthesisError("this laugh was performed without a model: it has no motion")
        return self.animation

    def voice(self) -> np.ndarray:
        """The sound; :class:`SynthesisError` if it was performed without a sample rate."""
        if self.sound is None:
            raise SynthesisError("this laugh was performed without a sample rate: it is silent")
        return self.sound


def perform(
    request: LaughRequest | LaughRecording,
    model: LaughModel | None,
    *,
    fps: float = 25.0,
    sample_rate: int | None = 44100,
    seed: int = 0,
    selection: SelectionMethod = "viterbi",
    smoother: Smoother = DEFAULT_SMOOTHER,
    idle: bool = True,
    voice: VoiceName = DEFAULT_VOICE,
    room: Room = "small",
) -> Performance:
    """The motion and the sound of ``request``, on one contour and one clock.

    Parameters
    ----------
    request : LaughRequest or LaughRecording
        A recording is heard as it is (``voice`` and ``room`` do not apply).
    model : LaughModel or None
        The trained models that make the motion; None for the sound only.
    fps : float
        Frame rate of the motion.
    sample_rate : int or None
        Sample rate of the sound; None for the motion only.
    seed : int
        Seeds everything random in the performance: the natural contour (when the request has
        no prosody), the voice's noise, jitter and shimmer, Perlin noise and idle motion.
    selection, smoother, idle
        As for :func:`synthesis.realize.realize`.
    voice : {"female", "male"}
        The laughter voice: the register of the natural contour (which the lips follow too)
        and the timbre of the sound.
    room : {"small", "none"}
        The sound as heard in a small room, or dry (for a room that adds its own).
    """
    recording = request if isinstance(request, LaughRecording) else None
    laugh = request.request if isinstance(request, LaughRecording) else request
    voiced = with_prosody(laugh, seed=seed, voice=voice)
    animation, report = None, None
    if model is not None:
        animation, report = realize_with_report(
            voiced, model, fps=fps, selection=selection, smoother=smoother, seed=seed, idle=idle
        )
    sound = None
    if sample_rate is not None and recording is not None:
        sound = resample(recording.samples, recording.sample_rate, sample_rate)
    elif sample_rate is not None:
        sound = synthesize_laugh(voiced, sample_rate=sample_rate, seed=seed, voice=voice, room=room)
        sound = sound.astype(np.float32)
    return Performance(voiced, animation, sound, sample_rate or 0, report)
