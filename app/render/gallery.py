"""The README's pictures: the agent's reference expressions from the front and the side.

``python -m app.render.gallery docs/images`` writes ``agent-<expression>-<view>.png``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Final

EXPRESSIONS: Final[dict[str, dict[str, float]]] = {
    "neutral": {},
    "polite-smile": {
        "raise_l_cornerlip": 120.0,
        "raise_r_cornerlip": 120.0,
        "stretch_l_cornerlip": 60.0,
        "stretch_r_cornerlip": 60.0,
    },
    "amused-smile": {
        "raise_l_cornerlip": 150.0,
        "raise_r_cornerlip": 150.0,
        "stretch_l_cornerlip": 90.0,
        "stretch_r_cornerlip": 90.0,
        "lift_l_cheek": 150.0,
        "lift_r_cheek": 150.0,
        "close_b_l_eyelid": 250.0,
        "close_b_r_eyelid": 250.0,
        "open_jaw": 80.0,
    },
    "laugh-apex": {
        "open_jaw": 500.0,
        "raise_l_cornerlip": 170.0,
        "raise_r_cornerlip": 170.0,
        "stretch_l_cornerlip": 120.0,
        "stretch_r_cornerlip": 120.0,
        "lift_l_cheek": 200.0,
        "lift_r_cheek": 200.0,
        "close_b_l_eyelid": 300.0,
        "close_b_r_eyelid": 300.0,
        "close_t_l_eyelid": 300.0,
        "close_t_r_eyelid": 300.0,
        "raise_l_i_eyebrow": -40.0,
        "raise_r_i_eyebrow": -40.0,
        "head_pitch": -0.15,
        "vt6.pitch": -0.04,
        "vt10.pitch": -0.03,
    },
}
"""FAP values (FAPU) and rotations (rad) of each reference expression."""


def render_gallery(folder: Path, *, size: tuple[int, int] = (960, 540)) -> list[Path]:
    """Render every expression from the front and the side into ``folder``; returns the files."""
    from PIL import Image

    from app.agent.model import build_agent
    from app.agent.pose import pose_from_values
    from app.render.camera import preset
    from app.render.offscreen import OffscreenRenderer

    model = build_agent()
    renderer = OffscreenRenderer(model, size, samples=4)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, values in EXPRESSIONS.items():
        for view in ("front", "side"):
            path = folder / f"agent-{name}-{view}.png"
            Image.fromarray(renderer.render(pose_from_values(model, values), preset(view))).save(
                path
            )
            written.append(path)
    renderer.release()
    return written


if __name__ == "__main__":
    for written_path in render_gallery(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/images")):
        print(written_path)
