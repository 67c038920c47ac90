"""A laugh recording as laughlab performs it: its samples and the request transcribed from it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.model import MAX_REQUEST_SECONDS, LaughRequest, Phoneme, fit_prosody
from synthesis.transcription.model import Transcriber

MIN_SECONDS = 0.1
SILENT_PEAK = 1e-4
"""A recording whose peak (DC offset removed) stays below -80 dBFS holds nothing to transcribe."""

DEFAULT_INTENSITY = 0.8
"""A recording's intensity (the same default as a request file without one)."""


@dataclass(frozen=True, slots=True)
class LaughRecording:
    """A recorded laugh: what is heard (the samples) and what drives the motion (the request).

    Attributes
    ----------
    request : LaughRequest
        Pseudo-phonemes (transcribed, or from a TextGrid beside the file) with the recording's
        own Praat prosody.
    samples : np.ndarray [shape=(n,)]
        The recording as read (mixed down to mono), float in [-1, 1].
    sample_rate : int
    source : str
        The file's name (informative).
    sha256 : str
        Of the file's bytes: which recording was played.
    """

    request: LaughRequest
    samples: np.ndarray = field(repr=False)
    sample_rate: int
    source: str = ""
    sha256: str = ""

    def __post_init__(self) -> None:
        samples = np.asarray(self.samples, dtype=np.float64)
        if samples.ndim != 1 or samples.size == 0:
            raise SynthesisError(f"recording samples must be (n,) and non-empty ({samples.shape})")
        samples.setflags(write=False)
        object.__setattr__(self, "samples", samples)
        if self.sample_rate <= 0:
            raise SynthesisError(f"sample_rate={self.sample_rate!r} must be > 0")


def check_recording(samples: np.ndarray, sample_rate: float) -> None:
    """Refuse what cannot be a laugh: too short, too long, silent or not finite samples."""
    duration = samples.size / sample_rate
    if duration < MIN_SECONDS:
        raise SynthesisError(
            f"the recording lasts {duration:.3f} s, shorter than {MIN_SECONDS:g} s"
        )
    if duration > MAX_REQUEST_SECONDS:
        raise SynthesisError(
            f"the recording lasts {duration:.1f} s, longer than {MAX_REQUEST_SECONDS:.0f} s"
        )
    if not np.isfinite(samples).all():
        raise SynthesisError("the recording holds non-finite samples")
    peak = float(np.max(np.abs(samples - samples.mean())))
    if peak < SILENT_PEAK:
        raise SynthesisError(f"the recording is silent (peak {peak:.2g}, below {SILENT_PEAK:g})")


def transcribe(
    samples: np.ndarray,
    sample_rate: float,
    transcriber: Transcriber,
    *,
    intensity: float = DEFAULT_INTENSITY,
) -> LaughRequest:
    """The laugh request of a recording: decoded pseudo-phonemes with its Praat prosody.

    Parameters
    ----------
    samples : np.ndarray [shape=(n,) or (n, C)]
        Any rate; several channels are mixed down.
    sample_rate : float
    transcriber : Transcriber
        Fitted (``LaughModel.transcriber``).
    intensity : float
        The request's intensity.

    Raises
    ------
    SynthesisError
        For a recording :func:`check_recording` refuses.
    """
    from synthesis.prosody import extract_prosody
    from synthesis.transcription.features import frame_features

    mono = np.asarray(samples, dtype=np.float64)
    mono = mono.mean(axis=1) if mono.ndim == 2 else mono
    check_recording(mono, sample_rate)
    prosody = extract_prosody(mono - mono.mean(), sample_rate)
    segments = transcriber.decode(frame_features(mono, sample_rate, prosody))
    phonemes = tuple(Phoneme(label, (end - start) / prosody.rate) for start, end, label in segments)
    duration = float(sum(p.duration for p in phonemes))
    prosody, _ = fit_prosody(prosody, duration)
    return LaughRequest(phonemes, prosody=prosody, intensity=intensity)
