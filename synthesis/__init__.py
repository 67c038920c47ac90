"""Laughter (and smile, speech, idle) motion synthesis.

Public API
----------
Data model
    PHONEMES, PAPER_COUNTS, Phoneme, Prosody, LaughRequest, Channel, Track, Animation,
    fit_prosody, SynthesisError, SynthesisWarning
"""

from synthesis.errors import SynthesisError, SynthesisWarning
from synthesis.model import Animation, Channel, LaughRequest, Phoneme, Prosody, Track, fit_prosody
from synthesis.phonemes import PAPER_COUNTS, PHONEMES

__all__ = [
    "PAPER_COUNTS",
    "PHONEMES",
    "Animation",
    "Channel",
    "LaughRequest",
    "Phoneme",
    "Prosody",
    "SynthesisError",
    "SynthesisWarning",
    "Track",
    "fit_prosody",
]
