"""The studies the demo runs (one home for the headless steps and the reactions video)."""

from __future__ import annotations

from synthesis.resources import ASSETS

STUDY = ASSETS / "studies" / "riddles-en.toml"
"""The English study: its first riddle and reaction laughs, and the scripted participants."""
