"""The 14 laughter pseudo-phonemes of Urbain, Çakmak & Dutoit (2013), in the paper's order."""

from __future__ import annotations

from typing import Final

from synthesis.errors import SynthesisError

PHONEMES: Final[tuple[str, ...]] = (
    "silence",
    "ne",
    "click",
    "nasal",
    "plosive",
    "fricative",
    "ic",
    "e",
    "o",
    "grunt",
    "cackle",
    "a",
    "glotstop",
    "vowel",
)
"""Pseudo-phoneme labels; Greta's ``phoSeqIndex`` files number them 1..14 in this order."""

PAPER_COUNTS: Final[dict[str, int]] = {
    "silence": 729,
    "ne": 105,
    "click": 27,
    "nasal": 126,
    "plosive": 45,
    "fricative": 514,
    "ic": 162,
    "e": 87,
    "o": 15,
    "grunt": 24,
    "cackle": 10,
    "a": 144,
    "glotstop": 9,
    "vowel": 0,
}
"""Occurrences in the head-tracked AVLaughterCycle sub-corpus (the paper, section 3)."""

VOICED: Final[frozenset[str]] = frozenset(
    {"nasal", "ic", "e", "o", "grunt", "cackle", "a", "vowel"}
)
"""Classes produced with vocal-fold vibration (they carry a pitch contour)."""

ALIASES: Final[dict[str, str]] = {"sil": "silence", "sp": "silence", "": "silence"}

_INDEX: Final[dict[str, int]] = {label: i for i, label in enumerate(PHONEMES)}


def normalize_label(label: str) -> str:
    """Return the canonical pseudo-phoneme for ``label`` (case-insensitive; ``sil`` → ``silence``).

    Raises
    ------
    SynthesisError
        If the label is not one of the 14 classes or an accepted alias.
    """
    key = label.strip().lower()
    key = ALIASES.get(key, key)
    if key not in _INDEX:
        # One bad label must not flood the one-line error (HTS full-context labels run long).
        shown = repr(label if len(label) <= 40 else label[:37] + "...")
        raise SynthesisError(
            f"unknown pseudo-phoneme label ({shown}); expected one of {', '.join(PHONEMES)}"
        )
    return key


def phoneme_index(label: str) -> int:
    """Position of ``label`` in :data:`PHONEMES` (0-based)."""
    return _INDEX[normalize_label(label)]
