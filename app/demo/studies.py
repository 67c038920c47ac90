"""The studies the demo runs (one home for the headless steps, the reactions and the window)."""

from __future__ import annotations

from synthesis.resources import ASSETS

STUDY = ASSETS / "studies" / "riddles-en.toml"
"""The English study: its first riddle and reaction laughs, and the scripted participants."""
DEMO_STUDY = ASSETS / "studies" / "demo-en.toml"
"""The window demo's two trials (the agent's riddle, then the user's)."""
