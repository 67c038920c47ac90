"""The README's pictures: the agents' reference expressions from the front and the side.

``python -m app.render.gallery docs/images`` writes ``agent-<expression>-<view>.png`` (the
female agent), ``agent-male-<expression>-<view>.png`` and ``agent-styles.png`` (both agents side
by side).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Final

import numpy as np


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


def gallery_name(style: str, expression: str, view: str) -> str:
    """File name of one picture: the female's keep the plain names, the male's say so."""
    prefix = "agent" if style == "female" else f"agent-{style}"
    return f"{prefix}-{expression}-{view}.png"


def render_gallery(folder: Path, *, size: tuple[int, int] = (960, 540)) -> list[Path]:
    """Render every expression of both agents from the front and the side into ``folder``, and
    ``agent-styles.png`` (the two agents side by side); returns the files."""
    from PIL import Image

    from app.agent.model import build_agent
    from app.agent.pose import pose_from_values
    from app.render.camera import preset
    from app.render.offscreen import OffscreenRenderer
    from experiment.agent_style import AGENT_STYLES

    folder.mkdir(parents=True, exist_ok=True)
    written = []
    stills: dict[tuple[str, str, str], np.ndarray] = {}
    for style in AGENT_STYLES:
        model = build_agent(style)
        renderer = OffscreenRenderer(model, size, samples=4)
        for name, values in EXPRESSIONS.items():
            for view in ("front", "side"):
                image = renderer.render(pose_from_values(model, values), preset(view))
                stills[style, name, view] = image
                path = folder / gallery_name(style, name, view)
                Image.fromarray(image).save(path)
                written.append(path)
        renderer.release()
    path = folder / "agent-styles.png"
    Image.fromarray(styles_sheet(stills, size)).save(path)
    return [*written, path]


def styles_sheet(
    stills: dict[tuple[str, str, str], np.ndarray], size: tuple[int, int]
) -> np.ndarray:
    """The two agents side by side: each one's neutral and laugh apex from the front and its
    neutral face from the side, the middle of each picture."""
    from PIL import Image, ImageDraw, ImageFont

    from app.render.offscreen import contact_sheet
    from experiment.agent_style import AGENT_STYLES

    middle = slice(size[0] * 27 // 100, size[0] * 71 // 100)
    font = ImageFont.load_default(size=18)
    images = []
    for style in AGENT_STYLES:
        for name, view in (("neutral", "front"), ("laugh-apex", "front"), ("neutral", "side")):
            image = Image.fromarray(np.ascontiguousarray(stills[style, name, view][:, middle]))
            ImageDraw.Draw(image).text((10, 8), f"{style}, {name}", fill=(30, 30, 30), font=font)
            images.append(np.asarray(image))
    return contact_sheet(images, columns=6, gap=4)


if __name__ == "__main__":
    for written_path in render_gallery(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/images")):
        print(written_path)
