"""Real offscreen rendering through EGL: what changes between expressions, and determinism."""

from __future__ import annotations

import moderngl
import numpy as np
import pytest

from app.agent import landmarks
from app.agent.model import AgentModel
from app.agent.pose import pose_from_values
from app.render import batches
from app.render.camera import VIEWS, preset
from app.render.offscreen import OffscreenRenderer, contact_sheet

LAUGH = {
    "open_jaw": 500.0,
    "raise_l_cornerlip": 150.0,
    "raise_r_cornerlip": 150.0,
    "stretch_l_cornerlip": 100.0,
    "stretch_r_cornerlip": 100.0,
    "lift_l_cheek": 150.0,
    "lift_r_cheek": 150.0,
}


def _screen(point: np.ndarray, size: tuple[int, int]) -> tuple[int, int]:
    clip = preset("front").view_projection(size[0] / size[1]) @ np.append(point, 1.0)
    x, y = clip[:2] / clip[3]
    return int((x * 0.5 + 0.5) * size[0]), int((0.5 - y * 0.5) * size[1])


def test_laugh_differs_in_the_mouth_not_the_background(
    model: AgentModel, offscreen: OffscreenRenderer
) -> None:
    camera = preset("front")
    neutral = offscreen.render(pose_from_values(model, {}), camera).astype(int)
    laugh = offscreen.render(pose_from_values(model, LAUGH), camera).astype(int)
    changed = np.abs(laugh - neutral).sum(axis=2) > 30
    column, row = _screen(np.array([0.0, landmarks.MOUTH_Y - 0.004, 0.09]), offscreen.size)
    mouth = changed[row - 4 : row + 5, column - 8 : column + 9]
    assert mouth.mean() > 0.3
    for corner in (changed[:20, :40], changed[:20, -40:], changed[-20:, :20], changed[-20:, -20:]):
        assert not corner.any()
    forehead_row = _screen(np.array([0.0, 1.72, 0.08]), offscreen.size)[1]
    assert changed[forehead_row - 2 : forehead_row + 3, column - 5 : column + 6].mean() < 0.05


def test_rendering_is_deterministic(model: AgentModel, offscreen: OffscreenRenderer) -> None:
    pose = pose_from_values(model, LAUGH | {"head_yaw": 0.1})
    first = offscreen.render(pose, preset("three-quarter"))
    second = offscreen.render(pose, preset("three-quarter"))
    assert first.shape == (180, 320, 3)
    np.testing.assert_array_equal(first, second)


def test_a_blink_hides_the_iris(model: AgentModel, offscreen: OffscreenRenderer) -> None:
    camera = preset("front")
    column, row = _screen(np.array([landmarks.EYE_X, landmarks.EYE_Y, 0.07]), offscreen.size)
    window = (slice(row - 2, row + 3), slice(column - 2, column + 3))
    open_eye = offscreen.render(pose_from_values(model, {}), camera)[window].astype(int)
    closed = {"close_t_l_eyelid": 1024.0, "close_b_l_eyelid": 1024.0}
    shut_eye = offscreen.render(pose_from_values(model, closed), camera)[window].astype(int)
    # the open eye shows the dark iris and pupil; the closed lid is skin with one lash line
    dark_open = (open_eye.sum(axis=2) < 400).sum()
    dark_shut = (shut_eye.sum(axis=2) < 400).sum()
    assert dark_open >= 8
    assert dark_shut <= dark_open / 2
    assert shut_eye.mean() > open_eye.mean() * 1.15


def test_contact_sheet_tiles_frames() -> None:
    frames = [np.full((10, 20, 3), i, dtype=np.uint8) for i in range(5)]
    sheet = contact_sheet(frames, columns=3, gap=2)
    assert sheet.shape == (2 * 10 + 3 * 2, 3 * 20 + 4 * 2, 3)
    assert sheet[2 + 10 + 2, 2, 0] == 3


def test_culled_parts_hide_nothing(
    model: AgentModel, gl_context: moderngl.Context, monkeypatch: pytest.MonkeyPatch
) -> None:
    poses = [pose_from_values(model, {}), pose_from_values(model, LAUGH | {"head_pitch": -0.2})]
    cameras = [preset(view) for view in VIEWS]

    def frames() -> list[np.ndarray]:
        renderer = OffscreenRenderer(model, (320, 180), ctx=gl_context)
        images = [renderer.render(p, c).astype(int) for p in poses for c in cameras]
        renderer.release()
        return images

    culled = frames()
    monkeypatch.setattr(batches, "CULLED_PARTS", frozenset())
    for with_culling, without in zip(culled, frames(), strict=True):
        changed = np.abs(with_culling - without).max(axis=2) > 8
        # a few silhouette pixels may differ where a mouth corner folds over
        assert changed.mean() < 0.001


def test_backdrop_copy_and_multisampled_frames_agree(
    model: AgentModel, offscreen: OffscreenRenderer, gl_context: moderngl.Context
) -> None:
    pose = pose_from_values(model, LAUGH)
    copied = offscreen.render(pose, preset("front")).astype(int)
    multisampled = OffscreenRenderer(model, offscreen.size, samples=4, ctx=gl_context)
    drawn = multisampled.render(pose, preset("front")).astype(int)
    multisampled.release()
    # the same picture, top row first, up to antialiased edges
    assert np.abs(copied - drawn).mean() < 1.5
    top, bottom = copied[:3].mean(axis=(0, 1)), copied[-3:, :3].mean(axis=(0, 1))
    assert top.sum() > bottom.sum()  # the background's light end is at the top


def test_a_released_renderer_leaves_the_context_clean(
    model: AgentModel, gl_context: moderngl.Context
) -> None:
    for _ in range(16):  # GL error flags stay set until read: drain what earlier tests left
        if gl_context.error == "GL_NO_ERROR":
            break
    first = OffscreenRenderer(model, (64, 36), ctx=gl_context)
    first.render(pose_from_values(model, {}), preset("front"))
    first.release()  # its framebuffer was still bound
    second = OffscreenRenderer(model, (64, 36), ctx=gl_context)
    assert gl_context.error == "GL_NO_ERROR"
    assert second.render(pose_from_values(model, {}), preset("front")).shape == (36, 64, 3)
    second.release()
