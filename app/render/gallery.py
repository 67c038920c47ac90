"""The README's pictures: the agent's reference expressions from the front and the side.

``python -m app.render.gallery docs/images`` writes ``agent-<expression>-<view>.png``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Final


def _both_sides(values: dict[str, float]) -> dict[str, float]:
    """Names with ``{side}`` and ``{contour}`` → values for the l/r sides and for the inner
    and outer lip contours (the synthesizer drives both)."""
    result = {}
    for pattern, value in values.items():
        for side in "lr":
            for contour in ("", "_o") if "{contour}" in pattern else ("",):
                result[pattern.format(side=side, contour=contour)] = value
    return result


EXPRESSIONS: Final[dict[str, dict[str, float]]] = {
    "neutral": {},
    "polite-smile": _both_sides(
        {
            "raise_{side}_cornerlip{contour}": 110.0,
            "stretch_{side}_cornerlip{contour}": 60.0,
        }
    ),
    "amused-smile": _both_sides(
        {
            "raise_{side}_cornerlip{contour}": 210.0,
            "stretch_{side}_cornerlip{contour}": 110.0,
            "lift_{side}_cheek": 160.0,
            "close_b_{side}_eyelid": 260.0,
        }
    )
    | {"open_jaw": 70.0},
    "laugh-apex": _both_sides(
        {
            "raise_{side}_cornerlip{contour}": 190.0,
            "stretch_{side}_cornerlip{contour}": 130.0,
            "lift_{side}_cheek": 170.0,
            "close_b_{side}_eyelid": 260.0,
            "close_t_{side}_eyelid": 280.0,
            "raise_{side}_i_eyebrow": -30.0,
        }
    )
    | {
        "open_jaw": 520.0,
        "raise_b_midlip": -200.0,
        "raise_b_midlip_o": -200.0,
        "head_pitch": -0.15,
        "vt6.pitch": -0.02,
        "vt10.pitch": -0.01,
        "vc4.pitch": 0.03,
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
