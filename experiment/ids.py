"""Participant IDs: what a valid one is, and how a bad one is shown in a one-line message."""

from __future__ import annotations

import re

from experiment.errors import ExperimentError

PARTICIPANT_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]{0,31}")
"""Participant IDs: letters, digits, ``-`` and ``_``, at most 32 characters, not starting with
``-`` (it would read as a command-line option, and as a formula in a spreadsheet)."""
SHOWN_CHARACTERS = 40
"""An invalid ID is shown in messages up to this many characters."""


def shown(value: object, limit: int = SHOWN_CHARACTERS) -> str:
    """``repr(value)``, cut to ``limit`` characters with the full length said after."""
    text = str(value)
    if len(text) <= limit:
        return repr(value)
    return f"{text[:limit]!r}… ({len(text)} characters)"


def check_participant_id(participant: str) -> str:
    """Return ``participant`` if it is a valid ID, else raise :class:`ExperimentError`."""
    if not isinstance(participant, str) or not PARTICIPANT_ID.fullmatch(participant):
        raise ExperimentError(
            "participant ID must be 1 to 32 letters, digits, '-' or '_', not starting with '-'"
            f" ({shown(participant)})"
        )
    return participant
