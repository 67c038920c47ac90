"""The agent drawn at a reduced internal resolution and upscaled: real GL (EGL), real pixels."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import moderngl
import numpy as np
import pytest

from app.agent.model import AgentModel
from app.agent.pose import Pose, pose_from_values
from app.desktop.app import FramedCamera
from app.render.camera import preset
from app.render.gallery import EXPRESSIONS
from app.render.laugh_figures import _face_box
from app.render.offscreen import OffscreenRenderer
from app.render.scaled import LEVELS, ScaledScene, Upscale, scaled_frame

SIZE = (640, 360)


@pytest.fixture(scope="module")
def apex(model: AgentModel) -> Pose:
    return pose_from_values(model, EXPRESSIONS["laugh-apex"])


@pytest.fixture(scope="module", params=["bilinear", "catmull-rom"])
def scene(request: pytest.FixtureRequest, offscreen: OffscreenRenderer) -> Iterator[ScaledScene]:
    upscale: Upscale = request.param
    made = ScaledScene(offscreen.ctx, offscreen.renderer, upscale=upscale, direct_at_full=False)
    yield made
    made.release()


def _direct(offscreen: OffscreenRenderer, pose: Pose, camera: FramedCamera) -> np.ndarray:
    ctx = offscreen.ctx
    color, depth = ctx.renderbuffer(SIZE, 4), ctx.depth_renderbuffer(SIZE)
    target = ctx.framebuffer([color], depth)
    target.use()
    ctx.viewport = (0, 0, *SIZE)
    offscreen.renderer.draw(pose, camera, aspect=SIZE[0] / SIZE[1])
    pixels = np.frombuffer(target.read(components=3), dtype=np.uint8)
    ctx.detect_framebuffer(0).use()  # none deleted stays bound (moderngl rebinds it)
    for resource in (target, color, depth):
        resource.release()
    return pixels.reshape(SIZE[1], SIZE[0], 3)[::-1].astype(int)


def _camera(shift: float = 0.0) -> FramedCamera:
    camera = preset("front")
    return FramedCamera(camera.eye, camera.target, camera.fov_y, shift=shift)


def test_full_scale_through_the_picture_equals_drawing_directly(
    offscreen: OffscreenRenderer, scene: ScaledScene, apex: Pose
) -> None:
    camera = _camera()
    direct = _direct(offscreen, apex, camera)
    upscaled = scaled_frame(scene, apex, camera, SIZE, 1.0).astype(int)
    assert np.abs(upscaled - direct).max() <= 2  # the filters interpolate: texel centres exact


@pytest.mark.parametrize("scale", LEVELS[1:])
def test_lower_scales_stay_close_on_the_face(
    model: AgentModel,
    offscreen: OffscreenRenderer,
    scene: ScaledScene,
    apex: Pose,
    scale: float,
) -> None:
    camera = _camera()
    rows, columns = _face_box(model, camera, SIZE)
    direct = _direct(offscreen, apex, camera)[rows, columns]
    upscaled = scaled_frame(scene, apex, camera, SIZE, scale)[rows, columns].astype(int)
    difference = np.abs(upscaled - direct)
    psnr = 10 * np.log10(255**2 / np.mean(difference.astype(float) ** 2))
    assert difference.mean() < 3.6, f"scale {scale}: mean difference {difference.mean():.2f}"
    assert psnr > 24.0, f"scale {scale}: PSNR {psnr:.1f} dB"
    # and it is the agent, drawn softer, not something else: skin where the skin is
    skin = lambda image: (image[..., 0] > 180) & (image[..., 2] < 190)  # noqa: E731
    assert (skin(upscaled) == skin(direct)).mean() > 0.97


@pytest.mark.parametrize("shift", [0.0, -0.45])
def test_the_columns_beside_the_agent_are_the_same_background(
    offscreen: OffscreenRenderer, scene: ScaledScene, apex: Pose, shift: float
) -> None:
    camera = _camera(shift)
    left, right = scene.columns(camera, SIZE)
    assert 0 <= left < right <= SIZE[0]
    assert right - left < 0.8 * SIZE[0]
    direct = _direct(offscreen, apex, camera)
    upscaled = scaled_frame(scene, apex, camera, SIZE, LEVELS[-1]).astype(int)
    beside = np.ones(SIZE[0], dtype=bool)
    beside[left:right] = False
    assert np.abs(upscaled[:, beside] - direct[:, beside]).max() <= 1
    # the agent lies wholly inside the upscaled columns: background at their edges
    for column in (left, right - 1):
        assert np.abs(upscaled[:, column] - direct[:, column]).max() <= 3
    # no seam where the two meet: neighbouring columns differ no more than anywhere else
    seam = np.abs(upscaled[:, left] - upscaled[:, max(left - 1, 0)]).max()
    assert seam <= 2


def test_a_resized_window_gets_pictures_of_its_size(
    offscreen: OffscreenRenderer, apex: Pose
) -> None:
    made = ScaledScene(offscreen.ctx, offscreen.renderer)
    try:
        for size in [(320, 180), (480, 270), (320, 180)]:
            frame = scaled_frame(made, apex, _camera(), size, 0.7)
            assert frame.shape == (size[1], size[0], 3)
            assert frame.std() > 10  # a picture, not a blank
        assert offscreen.ctx.error == "GL_NO_ERROR"
    finally:
        made.release()


WINDOW_SCRIPT = """
import sys
import numpy as np
from app.agent.model import build_agent
from app.agent.pose import pose_from_values
from app.render.camera import preset
from app.render.gallery import EXPRESSIONS
from app.render.window import Window, WindowOptions

model = build_agent()
window = Window(model, WindowOptions(size=(640, 360), vsync=False, render_scale=0.7))
pose = pose_from_values(model, EXPRESSIONS["laugh-apex"])
for frame in range(3):
    window.draw_pose(pose, preset("front"), frame / 60)
    shot = window.screenshot()
    window.swap()
window.close()
np.save(sys.argv[1], shot)
"""


@pytest.mark.slow
def test_the_window_shows_the_upscaled_picture(
    display: str, offscreen: OffscreenRenderer, apex: Pose, tmp_path: Path
) -> None:
    """``WindowOptions(render_scale=0.7)``: the window's pixels are the offscreen upscale's."""
    done = subprocess.run(
        [sys.executable, "-c", WINDOW_SCRIPT, str(tmp_path / "shot.npy")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    shot = np.load(tmp_path / "shot.npy").astype(int)
    made = ScaledScene(offscreen.ctx, offscreen.renderer)
    expected = scaled_frame(made, apex, preset("front"), SIZE, 0.7).astype(int)
    made.release()
    difference = np.abs(shot - expected)
    assert difference.mean() < 1.0
    assert (difference.max(axis=2) > 24).mean() < 0.002


def test_the_upscale_shader_leaves_no_gl_error(
    offscreen: OffscreenRenderer, scene: ScaledScene, apex: Pose
) -> None:
    # GL error flags stay set until read: drain what earlier tests of the shared context left
    for _ in range(16):
        if offscreen.ctx.error == "GL_NO_ERROR":
            break
    scaled_frame(scene, apex, _camera(), SIZE, 0.85)
    assert offscreen.ctx.error == "GL_NO_ERROR"
    assert isinstance(scene.program, moderngl.Program)
