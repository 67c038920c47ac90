"""The riddle study's fixed design: the four conditions, their factors and the nine items."""

from __future__ import annotations

from typing import Final, Literal

Condition = Literal["SS", "SL", "LS", "LL"]
Role = Literal["speaks", "listens"]
Expression = Literal["smiles", "laughs"]

CONDITIONS: Final[tuple[Condition, ...]] = ("SS", "SL", "LS", "LL")
"""Agent Speaks or Listens (first letter), then Smiles or Laughs (second letter)."""

ITEMS: Final = (
    "funny",
    "understood",
    "agent_liking",
    "spontaneous",
    "warm",
    "amusing",
    "stiff",
    "boring",
    "cold",
)
"""Questionnaire item keys in questionnaire order (the listener wording says amused, bored)."""

RATING_MIN: Final = 1
RATING_MAX: Final = 5


def role_of(condition: str) -> Role:
    """``"speaks"`` for SS and SL, ``"listens"`` for LS and LL."""
    return "speaks" if condition[0] == "S" else "listens"


def expression_of(condition: str) -> Expression:
    """``"smiles"`` for SS and LS, ``"laughs"`` for SL and LL."""
    return "smiles" if condition[1] == "S" else "laughs"
