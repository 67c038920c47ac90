"""The agent's look in a study: ``[agent] style``, and the laughter voice that goes with it.

A study shows a female or a male agent (``style``) and voices its laughs in a female or a male
voice (``laugh_voice``). Either key alone sets both, so a study that names one gets a matching
agent and voice; a study that sets both may pair them as it likes (to vary them apart).
"""

from __future__ import annotations

from typing import Final, Literal, cast

from experiment._toml import Table
from synthesis.voice.voices import VOICES, VoiceName

AgentStyleName = Literal["female", "male"]

AGENT_STYLES: Final[tuple[AgentStyleName, ...]] = ("female", "male")
"""The agent's styles, in the order ``--agent`` and the study configuration list them."""

DEFAULT_STYLE: Final[AgentStyleName] = "female"


def style_and_voice(table: Table) -> tuple[AgentStyleName, VoiceName]:
    """Read ``style`` and ``laugh_voice`` from the ``[agent]`` table; a missing one follows the
    other, both missing are :data:`DEFAULT_STYLE`."""
    style = table.choice("style", AGENT_STYLES, None) if table.has("style") else None
    voice = table.choice("laugh_voice", tuple(VOICES), None) if table.has("laugh_voice") else None
    table.used |= {"style", "laugh_voice"}
    chosen_style = style or (voice if voice in AGENT_STYLES else None) or DEFAULT_STYLE
    return cast(AgentStyleName, chosen_style), cast(VoiceName, voice or chosen_style)
