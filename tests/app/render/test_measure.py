"""The laugh a participant sees, measured on the three shipped laughs at the desktop's framing:
every call reads as laughter (corners up, eyes narrowed), the lips stay parted through a
bout, the skin beside the corners never folds, and the body's laugh is big enough to see; for
the female and the male agent alike."""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import moderngl
import numpy as np
import pytest

from app.agent.model import AgentModel, build_agent
from app.agent.pose import neutral_pose
from app.render.camera import preset
from app.render.laugh_figures import LAUGHS, MeasuredLaugh, measured_laugh
from app.render.measure import (
    LANDMARKS,
    between_calls,
    call_apexes,
    face_landmarks,
    folded_triangles,
    measure_poses,
    posed_landmarks,
    project,
)
from app.render.offscreen import OffscreenRenderer
from experiment.agent_style import AGENT_STYLES


@pytest.fixture(scope="module", params=AGENT_STYLES)
def model(request: pytest.FixtureRequest) -> AgentModel:
    """Every goal holds for both agents: they share the rig, not the proportions."""
    return build_agent(request.param)


SUSTAINED_S = 0.4
"""Calls closer than this follow each other in one bout: the lips must not shut between them."""


def eye_goal(intensity: float) -> float:
    """Largest eye aperture (of neutral) allowed at a call's apex: 0.8 at intensity 0.6, 0.65
    at 1, linear in between (and 0.8 below 0.6)."""
    return 0.8 - 0.15 * float(np.clip((intensity - 0.6) / 0.4, 0.0, 1.0))


@pytest.fixture(scope="module")
def offscreen_desktop(
    model: AgentModel, gl_context: moderngl.Context
) -> Iterator[OffscreenRenderer]:
    """The desktop window's picture size, drawn offscreen."""
    renderer = OffscreenRenderer(model, (1280, 720), ctx=gl_context)
    yield renderer
    renderer.release()


@pytest.fixture(scope="module")
def laughs(model: AgentModel) -> dict[str, MeasuredLaugh]:
    return {name: measured_laugh(model, name) for name in LAUGHS}


def test_the_neutral_face_measures_neutral(model: AgentModel) -> None:
    measures = measure_poses(model, [neutral_pose(model)], preset())
    assert measures.eye_aperture[0] == pytest.approx(1.0)
    assert measures.corner_rise[0] == pytest.approx(0.0, abs=1e-9)
    assert measures.mouth_opening[0] < 0.005
    assert measures.head_pitch[0] == pytest.approx(0.0, abs=1e-9)
    assert measures.shoulder_rise[0] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("name", LAUGHS)
def test_every_call_has_raised_corners_and_narrowed_eyes(
    laughs: dict[str, MeasuredLaugh], name: str
) -> None:
    laugh = laughs[name]
    measures = laugh.measures
    apexes = call_apexes(measures)
    assert len(apexes) >= 4
    # the corners stay above their neutral place and above the mouth's centre at every call
    assert measures.corner_rise[apexes].min() > 0.04
    assert measures.corner_height[apexes].min() > 0.1
    assert measures.eye_aperture[apexes].max() <= eye_goal(laugh.intensity)


@pytest.mark.parametrize("name", LAUGHS)
def test_the_lips_do_not_shut_between_the_calls_of_a_bout(
    laughs: dict[str, MeasuredLaugh], name: str
) -> None:
    measures = laughs[name].measures
    apexes = call_apexes(measures)
    sustained = np.diff(apexes) / measures.fps < SUSTAINED_S
    between = between_calls(measures, apexes)[sustained]
    assert between.size >= 2
    assert measures.mouth_opening[between].min() > 0.02
    # ...and they still open and close with the calls: every call opens the mouth at least
    # three times as wide as it is anywhere between the calls (3.2-3.9 for the shipped laughs
    # with the articulatory smoother, whose lips follow their targets through critically damped
    # dynamics; 4.4-6.9 with the boundary cross-fade, whose lips move faster than recorded ones)
    assert measures.mouth_opening[apexes].min() > 3 * measures.mouth_opening[between].max()


@pytest.mark.parametrize("name", LAUGHS)
def test_the_skin_beside_the_corners_never_folds(
    model: AgentModel, laughs: dict[str, MeasuredLaugh], name: str
) -> None:
    laugh = laughs[name]
    for frame in call_apexes(laugh.measures):
        assert folded_triangles(model, laugh.track.pose(int(frame))) == 0


def test_the_eyes_narrow_to_the_goal_at_intensity_1(model: AgentModel) -> None:
    laugh = measured_laugh(model, "reaction-long", intensity=1.0)
    apexes = call_apexes(laugh.measures)
    assert laugh.measures.eye_aperture[apexes].max() <= 0.65
    for frame in apexes:
        assert folded_triangles(model, laugh.track.pose(int(frame))) == 0


@pytest.mark.parametrize("name", LAUGHS)
def test_the_body_laughs_visibly_at_the_desktop_framing(
    laughs: dict[str, MeasuredLaugh], name: str
) -> None:
    laugh = laughs[name]
    measures = laugh.measures
    times = measures.times
    apexes = call_apexes(measures)
    # shoulders up by more than 15 px of the 1280x720 picture, shaking by 5 px or more per call
    assert measures.shoulder_rise.max() > 15.0
    swings = [np.ptp(measures.shoulder_rise[a : b + 1]) for a, b in itertools.pairwise(apexes)]
    assert min(swings) > 5.0
    # the torso leans back early in the laugh, then forward again
    early = measures.torso_lean[times < 0.4 * times[-1]].min()
    late = measures.torso_lean[times > 0.6 * times[-1]].max()
    assert early < -10.0
    assert late > early + 6.0
    if laugh.intensity >= 0.8:  # strong laughs throw the head back at the onset
        assert np.degrees(measures.head_pitch[times < 0.8].min()) < -8.0


def _luminance(image: np.ndarray) -> np.ndarray:
    return image.astype(float) @ np.array([0.299, 0.587, 0.114])


def test_the_landmarks_land_on_the_rendered_pixels(
    model: AgentModel, laughs: dict[str, MeasuredLaugh], offscreen_desktop: OffscreenRenderer
) -> None:
    """The projected mouth lies where the picture shows it, and beside the corners the skin
    stays as light as in the neutral face (no dark creases)."""
    laugh = laughs["reaction-long"]
    apexes = call_apexes(laugh.measures)
    apex = laugh.track.pose(int(apexes[np.argmax(laugh.measures.mouth_opening[apexes])]))
    found = face_landmarks(model)
    size, camera = offscreen_desktop.size, preset()
    at = {name: i for i, name in enumerate(LANDMARKS)}
    patches = []
    for pose in (neutral_pose(model), apex):
        image = _luminance(offscreen_desktop.render(pose, camera))
        pixels = project(posed_landmarks(model, found, pose), camera, size)
        mouth = 0.5 * (pixels[at["upper_lip"]] + pixels[at["lower_lip"]])
        x, y = np.round(mouth).astype(int)
        patches.append(
            {
                "mouth": image[y - 1 : y + 2, x - 1 : x + 2].mean(),
                "beside": min(
                    _beside(image, pixels[at[c]], pixels[at["upper_lip"]])
                    for c in ("l_corner", "r_corner")
                ),
            }
        )
    neutral, open_mouth = patches
    # at rest the lips meet; at the widest call the mouth is open between them, and dark
    # inside: where the landmarks put the mouth, the picture shows that
    assert neutral["mouth"] > open_mouth["mouth"] + 25.0
    assert open_mouth["beside"] > 0.8 * neutral["beside"]


def _beside(image: np.ndarray, corner: np.ndarray, middle: np.ndarray) -> float:
    """Darkest luminance of the skin just outside a mouth corner (10th percentile)."""
    outward = np.sign(corner[0] - middle[0])
    x0, y0 = np.round(corner).astype(int)
    left, right = sorted((x0 + int(outward * 3), x0 + int(outward * 12)))
    patch = image[y0 - 6 : y0 + 7, left : right + 1]
    return float(np.percentile(patch, 10))
