"""Where laughlab's shipped data lives (``assets/`` at the project root)."""

from __future__ import annotations

from pathlib import Path

ASSETS = Path(__file__).resolve().parents[1] / "assets"
"""The assets folder: shaders, riddles, studies, laughs, the default model."""
