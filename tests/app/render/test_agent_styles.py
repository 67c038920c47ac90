"""The two agents, rendered: the male's ears show where the female's bob covers hers, his jaw
and shoulders are broader, both laugh with crow's feet at the eyes' outer corners and without
grey back teeth at the mouth's corners."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import moderngl
import numpy as np
import pytest

from app.agent.ears import EAR_CENTRE
from app.agent.model import AgentModel, build_agent
from app.agent.pose import neutral_pose, pose_from_values
from app.agent.style import STYLES
from app.render.camera import Camera, preset
from app.render.gallery import EXPRESSIONS
from app.render.measure import face_landmarks, posed_landmarks, project
from app.render.offscreen import OffscreenRenderer
from app.render.renderer import outer_eye_corner
from experiment.agent_style import AGENT_STYLES
from synthesis.resources import ASSETS

LAUGHLAB = Path(sys.executable).parent / "laughlab"
LAUGH = ASSETS / "laughs" / "reaction-short.json"
SIZE = (640, 360)
CLOSE = Camera(eye=(0.0, 1.645, 0.5), target=(0.0, 1.64, 0.0))
"""A close-up of the face, so the eyes' corners and the mouth cover many pixels."""


@pytest.fixture(scope="module")
def agents() -> dict[str, AgentModel]:
    return {name: build_agent(name) for name in AGENT_STYLES}


@pytest.fixture(scope="module")
def renderers(
    agents: dict[str, AgentModel], gl_context: moderngl.Context
) -> Iterator[dict[str, OffscreenRenderer]]:
    made = {name: OffscreenRenderer(m, SIZE, ctx=gl_context) for name, m in agents.items()}
    yield made
    for renderer in made.values():
        renderer.release()


def _pixel(image: np.ndarray, point: tuple[float, float, float], camera: Camera) -> np.ndarray:
    x, y = project(np.array([point]), camera, SIZE)[0].round().astype(int)
    return image[y - 1 : y + 2, x - 1 : x + 2].reshape(-1, 3).mean(axis=0)


def _silhouette(image: np.ndarray, row: int) -> int:
    """Pixels of one row that are not the background (its leftmost pixels)."""
    background = image[row, :3].astype(int).mean(axis=0)
    return int(np.count_nonzero(np.abs(image[row].astype(int) - background).sum(axis=1) > 40))


def test_the_styles_share_the_rig() -> None:
    assert tuple(STYLES) == AGENT_STYLES
    female, male = build_agent("female"), build_agent("male")
    assert female.fap_names == male.fap_names
    assert female is build_agent(STYLES["female"])  # a name and its style are one model


def test_the_male_ears_show_where_the_bob_covers_them(
    renderers: dict[str, OffscreenRenderer], agents: dict[str, AgentModel]
) -> None:
    side = preset("side")
    ear = (0.085, EAR_CENTRE[0], EAR_CENTRE[1])
    colours = {name: _pixel(r.render(neutral_pose(agents[name]), side), ear, side)
               for name, r in renderers.items()}  # fmt: skip
    hair = np.asarray(STYLES["female"].hair)
    # the bob's hair is dark brown there; the male's ear is skin, far brighter and warmer
    assert colours["female"].max() < 130, (colours, hair)
    assert colours["male"][0] > 150
    assert colours["male"][0] - colours["male"][2] > 30


def test_the_male_jaw_and_shoulders_are_broader(
    renderers: dict[str, OffscreenRenderer], agents: dict[str, AgentModel]
) -> None:
    front = preset("front")
    jaw_row = int(project(np.array([[0.0, 1.572, 0.05]]), front, SIZE)[0, 1])
    shoulder_row = int(project(np.array([[0.0, 1.44, 0.0]]), front, SIZE)[0, 1])
    images = {name: r.render(neutral_pose(agents[name]), front) for name, r in renderers.items()}
    # below the bob's ends: the jaw alone; 6.5 mm more on each side is about 10 pixels here
    jaw = {name: _silhouette(image, jaw_row) for name, image in images.items()}
    assert jaw["male"] >= jaw["female"] + 7, jaw
    shoulders = {name: _silhouette(image, shoulder_row) for name, image in images.items()}
    assert shoulders["male"] >= shoulders["female"] * 1.06, shoulders


@pytest.mark.parametrize("name", AGENT_STYLES)
def test_crow_feet_appear_with_the_cheek_raise(
    renderers: dict[str, OffscreenRenderer], agents: dict[str, AgentModel], name: str
) -> None:
    model, renderer = agents[name], renderers[name]
    corner_x, corner_y = outer_eye_corner()
    # an arc 6 mm out from the left eye's outer corner, across the crow's feet's fan
    angles = np.linspace(-0.6, 0.4, 40)
    points = np.stack(
        [corner_x + 0.0065 * np.cos(angles), corner_y + 0.0065 * np.sin(angles) + 0.002,
         np.full_like(angles, 0.07)], -1,
    )  # fmt: skip
    pixels = project(points, CLOSE, SIZE).round().astype(int)

    def ripple(values: dict[str, float]) -> float:
        image = renderer.render(pose_from_values(model, values), CLOSE).astype(float)
        luminance = image[pixels[:, 1], pixels[:, 0]].mean(axis=1)
        return float(np.abs(np.diff(luminance)).sum())

    smile = {"raise_l_cornerlip": 100.0, "raise_r_cornerlip": 100.0}
    raised = smile | {"lift_l_cheek": 190.0, "lift_r_cheek": 190.0}
    assert ripple(raised) > 2.0 * ripple(smile) + 20.0


@pytest.mark.parametrize("name", AGENT_STYLES)
def test_no_grey_teeth_at_the_corners_of_a_laugh(
    renderers: dict[str, OffscreenRenderer], agents: dict[str, AgentModel], name: str
) -> None:
    model = agents[name]
    pose = pose_from_values(model, EXPRESSIONS["laugh-apex"])
    image = renderers[name].render(pose, CLOSE).astype(int)
    found = face_landmarks(model)
    marks = project(posed_landmarks(model, found, pose), CLOSE, SIZE)
    corners = [marks[list(found.vertices).index(side)] for side in ("l_corner", "r_corner")]
    grey = 0
    for corner in corners:
        x, y = corner.round().astype(int)
        inward = 1 if corner[0] < SIZE[0] / 2 else -1
        box = image[y - 6 : y + 7, min(x, x + 14 * inward) : max(x, x + 14 * inward)]
        spread = box.max(axis=-1) - box.min(axis=-1)
        level = box.mean(axis=-1)
        grey += int(np.count_nonzero((spread < 22) & (level > 60) & (level < 190)))
    assert grey <= 4


@pytest.mark.slow
def test_render_draws_the_agent_asked_for(tmp_path: Path) -> None:
    from PIL import Image

    sheets = {}
    for name in AGENT_STYLES:
        out = tmp_path / f"{name}.png"
        result = subprocess.run(
            [LAUGHLAB, "render", LAUGH, "--out", out, "--size", "320x180", "--agent", name],
            capture_output=True, text=True, timeout=300, check=False,
        )  # fmt: skip
        assert result.returncode == 0, result.stderr
        sheets[name] = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert sheets["female"].shape == sheets["male"].shape
    assert np.abs(sheets["female"] - sheets["male"]).sum(axis=-1).mean() > 2.0
    bad = subprocess.run(
        [LAUGHLAB, "render", LAUGH, "--out", tmp_path / "x.png", "--agent", "robot"],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert bad.returncode == 2
    assert "--agent" in bad.stderr
    assert "robot" in bad.stderr
