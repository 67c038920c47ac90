"""Regenerate ``docs/images/render-scale.png``: the laugh's apex at each internal resolution.

The agent is drawn as the desktop window draws it (1280×720, no MSAA) at each scale and
upscaled by the window's bilinear pass (Catmull-Rom for comparison), and the face is cropped at
one window pixel per pixel, as large as a participant sees it on a 1280×720 window; two more
rows enlarge the left eye (three times) and the mouth (twice). Each caption gives the mean
absolute difference from full resolution (0–255) over the face.

Usage: ``python docs/make_render_scale_figure.py [--out PNG]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from app.agent.model import build_agent
from app.agent.pose import pose_from_values
from app.render.camera import preset
from app.render.gallery import EXPRESSIONS
from app.render.laugh_figures import DESKTOP_SIZE, _face_box
from app.render.offscreen import contact_sheet, create_headless_context
from app.render.renderer import Renderer
from app.render.scaled import ScaledScene, scaled_frame

DETAILS: tuple[tuple[float, float, float, float, int], ...] = (
    (0.17, 0.20, 0.33, 0.15, 3),
    (0.25, 0.58, 0.50, 0.22, 2),
)
"""The enlarged rows: the left eye and the mouth, as (left, top, width, height) shares of the
face crop and the enlargement."""
DEFAULT_OUT = Path(__file__).parent / "images" / "render-scale.png"
SHOWN: tuple[tuple[float, str], ...] = (
    (1.0, "bilinear"),
    (0.85, "bilinear"),
    (0.7, "bilinear"),
    (0.6, "bilinear"),
    (0.5, "bilinear"),
    (0.7, "catmull-rom"),
)


def _captioned(image: np.ndarray, caption: str) -> np.ndarray:
    picture = Image.fromarray(np.ascontiguousarray(image))
    draw = ImageDraw.Draw(picture)
    font = ImageFont.load_default(size=15)
    draw.rectangle((0, 0, picture.width, 21), fill=(245, 245, 245))
    draw.text((5, 2), caption, fill=(30, 30, 30), font=font)
    return np.asarray(picture)


def _box(
    height: int, width: int, box: tuple[float, float, float, float, int]
) -> tuple[tuple[slice, slice], int]:
    left, top, wide, tall, zoom = box
    x, y = round(left * width), round(top * height)
    return (
        slice(y, y + round(tall * height)),
        slice(x, x + min(round(wide * width), width // zoom)),
    ), zoom


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args()
    model = build_agent()
    camera = preset("front")
    pose = pose_from_values(model, EXPRESSIONS["laugh-apex"])
    ctx = create_headless_context()
    renderer = Renderer(ctx, model)
    scenes = {
        name: ScaledScene(ctx, renderer, upscale=name, direct_at_full=True)  # type: ignore[arg-type]
        for name in ("catmull-rom", "bilinear")
    }
    rows, columns = _face_box(model, camera, DESKTOP_SIZE)
    reference = scaled_frame(scenes["bilinear"], pose, camera, DESKTOP_SIZE, 1.0)[rows, columns]
    height, width = reference.shape[:2]
    # eyes and mouth, enlarged: where a softer picture would show first
    details = [_box(height, width, box) for box in DETAILS]
    faces: list[np.ndarray] = []
    zooms: list[list[np.ndarray]] = [[] for _ in DETAILS]
    for scale, upscale in SHOWN:
        face = scaled_frame(scenes[upscale], pose, camera, DESKTOP_SIZE, scale)[rows, columns]
        difference = np.abs(face.astype(int) - reference.astype(int)).mean()
        label = f"{scale:.2f}" + (" Catmull-Rom" if upscale == "catmull-rom" else "")
        faces.append(_captioned(face, f"{label}  (diff {difference:.2f})"))
        for row, (detail, zoom) in zip(zooms, details, strict=True):
            part = np.repeat(np.repeat(face[detail], zoom, axis=0), zoom, axis=1)
            spare = width - part.shape[1]
            row.append(np.pad(part, ((0, 0), (0, spare), (0, 0)), constant_values=245))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    sheet = np.vstack(
        [
            contact_sheet(faces, columns=len(SHOWN), gap=4),
            *(contact_sheet(row, columns=len(SHOWN), gap=4) for row in zooms),
        ]
    )
    Image.fromarray(sheet).save(args.out)
    print(args.out, sheet.shape)


if __name__ == "__main__":
    main()
