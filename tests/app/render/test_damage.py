"""The agent's screen rectangle holds every vertex, and frames drawn over the last one's
rectangle only equal frames drawn whole."""

from __future__ import annotations

import moderngl
import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import Pose, pose_from_values, posed_positions
from app.render.camera import VIEWS, Camera, preset
from app.render.damage import PixelRect
from app.render.offscreen import OffscreenRenderer

SIZE = (320, 180)


def _poses(model: AgentModel, rng: np.random.Generator) -> list[Pose]:
    """Poses that move the head, the body and the face far apart."""
    poses = []
    for _ in range(6):
        values = {
            "open_jaw": float(rng.uniform(0, 900)),
            "stretch_l_cornerlip": float(rng.uniform(0, 200)),
            "lift_l_cheek": float(rng.uniform(0, 200)),
            "head_yaw": float(rng.uniform(-0.6, 0.6)),
            "head_pitch": float(rng.uniform(-0.4, 0.4)),
            "vt6.pitch": float(rng.uniform(-0.1, 0.1)),
        }
        poses.append(pose_from_values(model, values))
    return poses


def _projected(model: AgentModel, pose: Pose, camera: Camera, flip_y: bool) -> np.ndarray:
    """Pixel coordinates (GL's bottom-left origin) of every posed vertex in front of the camera."""
    positions = posed_positions(model, pose)
    clip = (
        camera.view_projection(SIZE[0] / SIZE[1])
        @ np.hstack([positions, np.ones((len(positions), 1))]).T
    )
    ndc = clip[:2] / clip[3]
    if flip_y:
        ndc[1] = -ndc[1]
    return np.stack([(ndc[0] + 1) / 2 * SIZE[0], (ndc[1] + 1) / 2 * SIZE[1]], axis=1)


def test_the_rectangle_holds_every_vertex(
    model: AgentModel, offscreen: OffscreenRenderer, rng: np.random.Generator
) -> None:
    renderer = offscreen.renderer
    offscreen.ctx.viewport = (0, 0, *SIZE)
    areas = []
    for pose in _poses(model, rng):
        for view in VIEWS:
            camera = preset(view)
            rect = renderer.screen_rect(pose, camera, aspect=SIZE[0] / SIZE[1], flip_y=True)
            pixels = _projected(model, pose, camera, flip_y=True)
            inside = (pixels[:, 0] >= 0) & (pixels[:, 0] < SIZE[0])
            inside &= (pixels[:, 1] >= 0) & (pixels[:, 1] < SIZE[1])
            x, y = pixels[inside].T
            assert x.min() >= rect.x0, (view, rect)
            assert x.max() <= rect.x1, (view, rect)
            assert y.min() >= rect.y0, (view, rect)
            assert y.max() <= rect.y1, (view, rect)
            areas.append(rect.area / (SIZE[0] * SIZE[1]))
    assert min(areas) < 0.7  # not merely the whole frame


def test_frames_drawn_over_the_last_equal_whole_frames(
    model: AgentModel, gl_context: moderngl.Context, rng: np.random.Generator
) -> None:
    kept = OffscreenRenderer(model, SIZE, ctx=gl_context)
    cameras = [preset("front"), preset("three-quarter"), preset("front", distance=0.8)]
    for k, pose in enumerate(_poses(model, rng)):
        camera = cameras[k % len(cameras)]
        over_last = kept.render(pose, camera)
        fresh = OffscreenRenderer(model, SIZE, ctx=gl_context)  # its first frame is whole
        np.testing.assert_array_equal(over_last, fresh.render(pose, camera))
        fresh.release()
    kept.release()


def test_pixel_rect_union_and_empty() -> None:
    a, b = PixelRect(10, 20, 30, 40), PixelRect(25, 5, 50, 30)
    assert a.union(b) == PixelRect(10, 5, 50, 40)
    empty = PixelRect(0, 0, 0, 0)
    assert empty.empty
    assert empty.area == 0
    assert a.union(empty) == a
    assert empty.union(b) == b
    assert a.scissor == (10, 20, 20, 20)


def test_pixel_rect_minus_leaves_disjoint_pieces() -> None:
    outer, hole = PixelRect(0, 0, 10, 8), PixelRect(3, 2, 6, 5)
    pieces = outer.minus(hole)
    assert sum(piece.area for piece in pieces) == outer.area - hole.area
    for i, piece in enumerate(pieces):
        assert piece.intersect(hole).empty
        assert all(piece.intersect(other).empty for other in pieces[i + 1 :])
    assert outer.minus(PixelRect(20, 20, 30, 30)) == (outer,)
    assert hole.minus(outer) == ()
