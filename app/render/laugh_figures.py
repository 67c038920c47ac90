"""The pictures of a laugh in ``docs/``: its measured curves, a contact sheet of the face, and
the laugh's apex beside the neutral face at the desktop's framing.

``python -m app.render.laugh_figures docs/images`` writes ``laugh-curves.png`` (the measures of
:mod:`app.render.measure` over the three shipped laughs), ``laugh-sheet.png`` (``demo-laugh``
at 10 frames per second, cropped to the face), ``laugh-apex-neutral.png`` and, for the male
agent, ``laugh-apex-neutral-male.png``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import PoseTrack, neutral_pose
from app.render.camera import Camera, preset
from app.render.measure import (
    LANDMARKS,
    FaceMeasures,
    call_apexes,
    face_landmarks,
    measure_track,
    posed_landmarks,
    project,
)
from app.render.offscreen import OffscreenRenderer, contact_sheet

LAUGHS: Final[tuple[str, ...]] = ("reaction-short", "reaction-long", "demo-laugh")
"""The shipped laughs (``assets/laughs/<name>.json``)."""

DESKTOP_SIZE: Final[tuple[int, int]] = (1280, 720)
"""The desktop window's size; its camera is :func:`~app.render.camera.preset` ``front``."""


@dataclass(frozen=True, slots=True)
class MeasuredLaugh:
    """A shipped laugh performed, posed and measured at the desktop's framing."""

    name: str
    intensity: float
    track: PoseTrack
    measures: FaceMeasures


def measured_laugh(
    model: AgentModel, name: str, *, seed: int = 0, intensity: float | None = None
) -> MeasuredLaugh:
    """Perform the shipped laugh ``name`` with the default model and measure every frame
    (at its own intensity, or at ``intensity``)."""
    from dataclasses import replace

    from synthesis.bundle import default_model
    from synthesis.io import read_request
    from synthesis.perform import perform
    from synthesis.resources import ASSETS

    request = read_request(ASSETS / "laughs" / f"{name}.json")
    if intensity is not None:
        request = replace(request, intensity=intensity)
    animation = perform(request, default_model(), sample_rate=None, seed=seed).motion()
    track = PoseTrack(model, animation)
    return MeasuredLaugh(name, request.intensity, track, measure_track(model, track, preset()))


def plot_curves(laughs: list[MeasuredLaugh], path: Path) -> None:
    """Mouth, corners, eyes, head and shoulders over time, one line per laugh; dots at the
    calls' apexes and the eye goals as dashed lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (
        ("mouth_opening", "mouth opening\n(inter-ocular)", 1.0),
        ("corner_height", "corners above\nmouth centre", 1.0),
        ("eye_aperture", "eye aperture\n(of neutral)", 1.0),
        ("head_pitch", "head pitch (°)\n(− = back)", float(np.degrees(1.0))),
        ("shoulder_rise", "shoulder rise\n(px at 1280×720)", 1.0),
    )
    figure, axes = plt.subplots(len(panels), 1, figsize=(8.0, 9.0), sharex=True)
    colours = ("tab:blue", "tab:orange", "tab:green")
    for laugh, colour in zip(laughs, colours, strict=False):
        apexes = call_apexes(laugh.measures)
        times = laugh.measures.times
        for axis, (field, _, scale) in zip(axes, panels, strict=True):
            values = getattr(laugh.measures, field) * scale
            axis.plot(
                times, values, color=colour, lw=1.4, label=f"{laugh.name} ({laugh.intensity:g})"
            )
            axis.plot(times[apexes], values[apexes], "o", color=colour, ms=3.5)
    for goal, text in ((0.8, "goal at 0.6"), (0.65, "goal at 1")):
        axes[2].axhline(goal, color="grey", lw=0.8, ls="--")
        axes[2].text(0.02, goal + 0.02, text, fontsize=7, color="grey")
    axes[1].axhline(0.0, color="grey", lw=0.8)
    for axis, (_, label, _) in zip(axes, panels, strict=True):
        axis.set_ylabel(label, fontsize=8)
        axis.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    figure.suptitle("Shipped laughs measured at the desktop's framing (dots: call apexes)")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _face_box(model: AgentModel, camera: Camera, size: tuple[int, int]) -> tuple[slice, slice]:
    """Rows and columns of the face (brows to chin) in a picture of ``size``."""
    found = face_landmarks(model)
    pixels = project(posed_landmarks(model, found, neutral_pose(model)), camera, size)
    eyes = pixels[[LANDMARKS.index("l_eye"), LANDMARKS.index("r_eye")]].mean(axis=0)
    mouth = pixels[LANDMARKS.index("upper_lip")]
    span = mouth[1] - eyes[1]
    top, bottom = round(eyes[1] - 0.95 * span), round(mouth[1] + 0.8 * span)
    half = round(0.45 * (bottom - top))
    middle = round(eyes[0])
    return slice(max(top, 0), min(bottom, size[1])), slice(middle - half, middle + half)


def face_sheet(
    renderer: OffscreenRenderer, track: PoseTrack, camera: Camera, *, rate: float = 10.0
) -> np.ndarray:
    """The laugh at ``rate`` frames per second, cropped to the face, as one contact sheet."""
    from PIL import Image, ImageDraw, ImageFont

    rows, columns = _face_box(renderer.renderer.model, camera, renderer.size)
    font = ImageFont.load_default(size=14)
    images = []
    for time in np.arange(0.0, track.duration, 1.0 / rate):
        frame = renderer.render(track.at(float(time)), camera)[rows, columns]
        image = Image.fromarray(np.ascontiguousarray(frame))
        draw = ImageDraw.Draw(image)
        draw.rectangle((0, 0, 44, 19), fill=(245, 245, 245))
        draw.text((5, 2), f"{time:.1f} s", fill=(30, 30, 30), font=font)
        images.append(np.asarray(image))
    return contact_sheet(images, columns=10, gap=3)


def apex_and_neutral(
    renderer: OffscreenRenderer, laugh: MeasuredLaugh, camera: Camera
) -> np.ndarray:
    """Neutral and the laugh's apex side by side: the middle of the desktop's picture.

    The apex is the call at which the body is furthest from neutral (shoulders up, head back),
    so a still shows what the motion does.
    """
    from PIL import Image, ImageDraw, ImageFont

    measures = laugh.measures
    apexes = call_apexes(measures)
    apex = int(
        apexes[np.argmax(measures.shoulder_rise[apexes] - measures.head_pitch[apexes] * 100)]
    )
    width = renderer.size[0]
    middle = slice(width // 4, 3 * width // 4)
    font = ImageFont.load_default(size=18)
    captions = (
        "neutral",
        f"{laugh.name}, {measures.times[apex]:.2f} s: "
        f"shoulders +{measures.shoulder_rise[apex]:.0f} px, "
        f"head {np.degrees(measures.head_pitch[apex]):+.0f}°",
    )
    images = []
    for pose, caption in zip(
        (neutral_pose(renderer.renderer.model), laugh.track.pose(apex)), captions, strict=True
    ):
        image = Image.fromarray(np.ascontiguousarray(renderer.render(pose, camera)[:, middle]))
        ImageDraw.Draw(image).text((10, 8), caption, fill=(30, 30, 30), font=font)
        images.append(np.asarray(image))
    return contact_sheet(images, columns=2, gap=6)


def render_laugh_figures(folder: Path) -> list[Path]:
    """Write the three pictures into ``folder``; returns their paths."""
    from PIL import Image

    from app.agent.model import build_agent

    model = build_agent()
    laughs = [measured_laugh(model, name) for name in LAUGHS]
    folder.mkdir(parents=True, exist_ok=True)
    curves, sheet, side = (folder / f"laugh-{n}.png" for n in ("curves", "sheet", "apex-neutral"))
    plot_curves(laughs, curves)
    camera = preset()
    # the desktop's camera and picture: the face as large as a participant sees it
    renderer = OffscreenRenderer(model, DESKTOP_SIZE, samples=4)
    Image.fromarray(face_sheet(renderer, laughs[2].track, camera)).save(sheet)
    Image.fromarray(apex_and_neutral(renderer, laughs[1], camera)).save(side)
    renderer.release()
    # the male agent laughs the same laugh with the same rig
    male = build_agent("male")
    male_side = folder / "laugh-apex-neutral-male.png"
    renderer = OffscreenRenderer(male, DESKTOP_SIZE, samples=4)
    laugh = measured_laugh(male, LAUGHS[1])
    Image.fromarray(apex_and_neutral(renderer, laugh, camera)).save(male_side)
    renderer.release()
    return [curves, sheet, side, male_side]


if __name__ == "__main__":
    for written in render_laugh_figures(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/images")):
        print(written)
