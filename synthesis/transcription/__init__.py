"""Transcription: a laugh recording → a laugh request (pseudo-phonemes with Praat prosody).

Public API
----------
Transcriber, TranscriberStatistics
    The hidden semi-Markov model over frame features and its sufficient statistics.
frame_features, FEATURE_NAMES
    What the transcriber reads at each 10 ms frame.
transcribe
    Samples → :class:`~synthesis.model.LaughRequest`.
LaughRecording, check_recording
    A recorded laugh with the request that drives the motion (files: ``synthesis.io``).
viterbi_segments
    The decoder alone (a pure function over arrays).

See ``docs/transcription.md`` for the features, the model and its held-out scores.
"""

from synthesis.transcription.decode import viterbi_segments
from synthesis.transcription.features import FEATURE_NAMES, frame_features
from synthesis.transcription.model import Transcriber, TranscriberStatistics
from synthesis.transcription.recording import LaughRecording, check_recording, transcribe

__all__ = [
    "FEATURE_NAMES",
    "LaughRecording",
    "Transcriber",
    "TranscriberStatistics",
    "check_recording",
    "frame_features",
    "transcribe",
    "viterbi_segments",
]
