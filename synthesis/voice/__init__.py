"""laughlab's parametric laughter voice: laugh requests rendered as sound.

Public API
----------
synthesize_laugh
    A laugh request → mono samples in [-1, 1], aligned with its phonemes.
with_prosody
    A request carrying the prosody its lips and voice share (the natural contour if none).
natural_prosody
    The pitch and energy contour of a laugh over given phonemes, when none was measured.
measure_speed
    Seconds of laughter the voice renders per second of computation.
VOICES, VoiceProfile, VoiceName
    The two laughter voices ("female", "male") and what distinguishes them.
"""

from synthesis.voice.contour import natural_prosody, with_prosody
from synthesis.voice.render import synthesize_laugh
from synthesis.voice.speed import measure_speed
from synthesis.voice.voices import VOICES, VoiceName, VoiceProfile

__all__ = [
    "VOICES",
    "VoiceName",
    "VoiceProfile",
    "measure_speed",
    "natural_prosody",
    "synthesize_laugh",
    "with_prosody",
]
