"""The two laughter voices, female and male: register, vocal-tract length, room.

Laughter's F0 averages about 420 Hz in women and 280 Hz in men (Bachorowski, Smoski & Owren
2001); a man's vocal tract is about 15 % longer, which lowers every formant by as much. The
voice is heard as it reaches a listener about a metre away in a small furnished room (see
:data:`ROOM_DECAY_SECONDS`): a dry synthetic voice cut to digital silence between calls sounds
like a string of separate sound effects, not like one person laughing.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final, Literal

from synthesis.errors import SynthesisError

VoiceName = Literal["female", "male"]
Room = Literal["small", "none"]


@dataclass(frozen=True, slots=True)
class VoiceProfile:
    """What distinguishes one laughter voice from the other.

    Parameters
    ----------
    f0_mean : float
        Mean F0 (Hz) of the natural contour's bouts.
    formant_scale : float
        Factor on every formant frequency (vocal-tract length).
    """

    f0_mean: float
    formant_scale: float


VOICES: Final[dict[str, VoiceProfile]] = {
    "female": VoiceProfile(f0_mean=420.0, formant_scale=1.0),
    "male": VoiceProfile(f0_mean=280.0, formant_scale=0.86),
}
DEFAULT_VOICE: Final[VoiceName] = "female"

ROOM_DECAY_SECONDS: Final = 0.05
"""Time constant of the room's reverberant tail: RT60 = 6.9 x this, about 0.35 s, a small
furnished room such as a lab's testing room."""
ROOM_DIRECT_TO_REVERBERANT_DB: Final = 2.0
"""Direct sound over the reverberant tail, for a listener about a metre from the speaker."""
ROOM_TAIL_SECONDS: Final = 7 * ROOM_DECAY_SECONDS
"""Length of the room's response: its tail has decayed by 60 dB by then, and the output of a
silence is exact zeros from this long after the last sound."""


def voice_profile(voice: str) -> VoiceProfile:
    """The profile of ``voice``; :class:`SynthesisError` quoting it if there is none."""
    try:
        return VOICES[voice]
    except (KeyError, TypeError):
        raise SynthesisError(
            f"voice={voice!r} must be one of {', '.join(repr(v) for v in VOICES)}"
        ) from None


def check_room(room: str) -> None:
    """:class:`SynthesisError` quoting ``room`` unless it is ``"small"`` or ``"none"``."""
    if room not in ("small", "none"):
        raise SynthesisError(f"room={room!r} must be 'small' or 'none'")
