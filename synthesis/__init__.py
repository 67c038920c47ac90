"""Laughter (and smile, speech, idle) motion synthesis.

Public API
----------
Data model
    PHONEMES, PAPER_COUNTS, Phoneme, Prosody, LaughRequest, Channel, Track, Animation,
    fit_prosody, SynthesisError, SynthesisWarning
Prosody and request files
    extract_prosody, read_request, write_request
"""

from synthesis.errors import SynthesisError, SynthesisWarning
from synthesis.io import read_request, write_request
from synthesis.model import Animation, Channel, LaughRequest, Phoneme, Prosody, Track, fit_prosody
from synthesis.phonemes import PAPER_COUNTS, PHONEMES
from synthesis.prosody import extract_prosody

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
    "extract_prosody",
    "fit_prosody",
    "read_request",
    "write_request",
]
