"""The agent at an adaptive internal resolution: drawn smaller, stretched over the window.

On a CPU rasterizer (Mesa's llvmpipe) much of a frame's cost is pixels filled, so drawing the
agent and its background at a scale ``s`` of the window's size saves about ``1 - s²`` of the
fill; an upscale pass (``assets/shaders/upscale.glsl``, bilinear, or a sharper Catmull-Rom)
brings the picture back to the window's size, and the screens are drawn over it at full
resolution. :class:`ScaleController` picks the scale from the frame times on the loop's
injected clock, :class:`ScaledScene` draws at it.

``LEVELS`` runs from full resolution down to the floor, 0.7 of the window's size: on a
1280×720 window seen from 60–80 cm the laugh's apex drawn at 1.0 and 0.85 cannot be told
apart, and at 0.7 only the finest lines (crow's feet, lashes) are a little softer; at 0.6 the
lashes and teeth blur and on llvmpipe the frame is no faster than at 0.7
(``docs/images/render-scale.png``, ``docs/performance.md``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from statistics import median
from typing import Literal

import moderngl
import numpy as np

from app.agent.pose import Pose
from app.errors import CommandError
from app.render.camera import Camera
from app.render.damage import PixelRect
from app.render.renderer import BACKGROUND_ROWS, Renderer, load_program

LEVELS: tuple[float, ...] = (1.0, 0.85, 0.7)
"""Internal resolutions the controller steps among, full first; the last is the floor."""

FRAME_BUDGET = 1.0 / 60.0
"""Seconds a frame may take: 60 fps."""

WINDOW_FRAMES = 30
"""Frames whose median interval decides a step (about half a second at 60 fps)."""

SLOW = 1.03
"""Step down when the median interval exceeds the budget by this factor (under ~58 fps; with
vsync the intervals sit at the refresh, 16.7 ms, or jump to twice it)."""

ROOM = 0.85
"""Step up when the frame predicted at the next level up stays under this share of the budget."""

STALL = 1.0
"""Intervals this long or longer (s) are a stall (a session loading its media), not a frame."""

WORSE = 1.02
"""A step down is undone when the median interval after it exceeds the one before by this
factor: the upscale cost more than the smaller picture saved. (Merely no faster is kept: a
window's median on a shared machine varies by a few per cent, more than the gain of one
level.)"""

PROBE_WINDOWS = 8
"""Windows a step that was undone holds further steps that way, doubled each time it happens
again (up to ``MAX_PROBE_WINDOWS``); with vsync, also the windows on time before a try one
level up (the interval is the refresh however light the frame)."""

MAX_PROBE_WINDOWS = 128

MARGIN = 0.08
"""NDC units (1 = half the window's width) added each side of the agent's projected rest hull:
head turns, leans and shoulder rises stay inside the picture."""

COLUMN_STEP = 32
"""The picture's width is a multiple of this many window pixels."""

Upscale = Literal["catmull-rom", "bilinear"]


def check_scale(scale: float, *, where: str = "--render-scale") -> float:
    """A fixed render scale as given for experiments: in (0.25, 1.0].

    Raises
    ------
    CommandError
        Out of range.
    """
    if not 0.25 <= scale <= 1.0:
        raise CommandError(f"{where}={scale} must be between 0.25 and 1.0 (1.0: full resolution)")
    return float(scale)


class ScaleController:
    """Steps the agent's internal resolution among ``levels`` to keep frames on budget.

    Fed the loop's clock once per frame (:meth:`update`); every ``frames`` intervals it looks at
    their median. Over ``SLOW`` × budget it steps one level down; when the frame predicted one
    level up (the median × the ratio of pixels, an overestimate since the screens and the swap
    do not shrink) fits in ``ROOM`` × budget, one level up. The gap between the two thresholds
    (the pixel ratio of neighbouring levels is about 1.4) is the hysteresis. A step the next
    window undoes (a smaller picture that was slower, a larger one that was too slow) holds
    steps that way for ``PROBE_WINDOWS`` windows, twice as long each time it happens again: the
    scale settles instead of flickering, also where drawing smaller does not pay.

    Parameters
    ----------
    levels : sequence of float
        Scales in (0, 1], decreasing; one level fixes the scale.
    budget : float
        Seconds per frame.
    frames : int
        Intervals per decision.
    probe : bool
        The window swaps on vsync (intervals never fall under the refresh, so there is no
        telling the room above): after ``PROBE_WINDOWS`` windows on time, try one level up.
    """

    def __init__(
        self,
        levels: Sequence[float] = LEVELS,
        *,
        budget: float = FRAME_BUDGET,
        frames: int = WINDOW_FRAMES,
        probe: bool = False,
    ) -> None:
        levels = tuple(float(level) for level in levels)
        if not levels or any(not 0.0 < level <= 1.0 for level in levels):
            raise CommandError(f"render scale levels {levels} must each be in (0, 1]")
        if any(low >= high for high, low in pairwise(levels)):
            raise CommandError(f"render scale levels {levels} must decrease")
        self.levels, self.budget, self.frames, self.probe = levels, budget, frames, probe
        self.level = 0
        self._intervals: list[float] = []
        self._last: float | None = None
        self._patience = PROBE_WINDOWS
        self._hold = {1: 0, -1: 0}  # windows before the next step down (+1) or up (-1)
        self._stepped, self._before, self._on_time = 0, 0.0, 0

    @property
    def scale(self) -> float:
        return self.levels[self.level]

    def restart(self) -> None:
        """Forget the last frame's time (the loop paused; the next interval would be false)."""
        self._last = None

    def update(self, now: float) -> float:
        """The scale for the frame starting at ``now`` (seconds on the loop's clock)."""
        if self._last is not None and 0.0 <= now - self._last < STALL:
            self._intervals.append(now - self._last)
        self._last = now
        if len(self._intervals) >= self.frames:
            self._decide(median(self._intervals))
            self._intervals.clear()
        return self.scale

    def _decide(self, interval: float) -> None:
        stepped, self._stepped = self._stepped, 0
        for way in self._hold:
            self._hold[way] = max(0, self._hold[way] - 1)
        slow = interval > self.budget * SLOW
        if (stepped == 1 and interval > self._before * WORSE) or (stepped == -1 and slow):
            self._hold[stepped] = self._patience  # undone: not that way again for a while
            self._patience = min(2 * self._patience, MAX_PROBE_WINDOWS)
            self._step(-stepped, interval)
            self._stepped = 0  # going back is no new try
            return
        if stepped:
            self._patience = max(PROBE_WINDOWS, self._patience // 2)
        if slow:
            self._on_time = 0
            self._step(1, interval)
        elif self.level > 0:
            predicted = interval * (self.levels[self.level - 1] / self.scale) ** 2
            self._on_time += 1
            if predicted < self.budget * ROOM or (self.probe and self._on_time >= self._patience):
                self._step(-1, interval)

    def _step(self, way: int, interval: float) -> None:
        """One level down (``way`` 1) or up (-1), unless held or at the end."""
        level = self.level + way
        if self._hold[way] or not 0 <= level < len(self.levels):
            return
        self.level, self._stepped, self._before, self._on_time = level, way, interval, 0


def internal_size(size: tuple[int, int], scale: float) -> tuple[int, int]:
    """The picture's size at ``scale`` of ``size`` (at least one pixel)."""
    return max(1, round(size[0] * scale)), max(1, round(size[1] * scale))


@dataclass(frozen=True, slots=True)
class ColumnCamera(Camera):
    """What ``base`` shows between the picture's columns ``left`` and ``right`` (NDC x),
    stretched over the whole viewport."""

    base: Camera | None = None
    left: float = -1.0
    right: float = 1.0

    def view_projection(self, aspect: float) -> np.ndarray:
        assert self.base is not None
        crop = np.eye(4)
        crop[0, 0] = 2.0 / (self.right - self.left)
        crop[0, 3] = -(self.left + self.right) / (self.right - self.left)
        return crop @ self.base.view_projection(aspect)


class ScaledScene:
    """Draws the background and the agent at a scale of the window, upscaled into the window.

    Only the window's columns the agent can reach (its rest mesh's convex hull projected,
    widened by ``MARGIN`` for its motion) go through the smaller picture and the upscale; the
    columns beside them are pure background, drawn straight into the window by the renderer's
    own background shader (the background changes from row to row only, so the two meet without
    a seam). On llvmpipe the upscale costs as much per pixel as drawing the agent saves, so
    what it skips matters. At scale 1.0 the agent is drawn straight into the window.

    Parameters
    ----------
    ctx : moderngl.Context
        The window's context.
    renderer : Renderer
    upscale : {"bilinear", "catmull-rom"}
        The upscale's filter. Catmull-Rom is a little sharper but samples five times per
        pixel: on llvmpipe it costs more than the smaller picture saves.
    direct_at_full : bool
        Off: scale 1.0 goes through the picture and the upscale pass too (tests compare them).
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        renderer: Renderer,
        *,
        upscale: Upscale = "bilinear",
        direct_at_full: bool = True,
    ) -> None:
        self.ctx, self.renderer, self.direct_at_full = ctx, renderer, direct_at_full
        defines = ("BILINEAR",) if upscale == "bilinear" else ()
        self.program = load_program(ctx, "upscale", defines)
        self._vao = ctx.vertex_array(self.program, [])
        self.background = load_program(ctx, "background")
        style = renderer.model.style
        for name, value in (
            ("top_color", style.background_top),
            ("bottom_color", style.background_bottom),
            ("rows", BACKGROUND_ROWS),
            ("flip", 1.0),
        ):
            self.background[name].value = value  # type: ignore[union-attr]
        self._background_vao = ctx.vertex_array(self.background, [])
        from scipy.spatial import ConvexHull

        positions = renderer.model.mesh.positions
        hull = positions[ConvexHull(positions).vertices]
        self._hull = np.hstack([hull, np.ones((len(hull), 1))]).T
        self._pictures: dict[tuple[int, int], tuple[moderngl.Framebuffer, moderngl.Texture]] = {}

    def columns(self, camera: Camera, size: tuple[int, int]) -> tuple[int, int]:
        """The window's columns [left, right) the agent can reach in ``camera``'s view, in
        steps of ``COLUMN_STEP`` pixels (a picture keeps its size while the camera glides)."""
        width, height = size
        clip = camera.view_projection(width / max(height, 1)) @ self._hull
        depth = np.maximum(clip[3], 1e-6)
        seen = np.abs(clip[1] / depth) <= 1.05  # the body below the window's edge is no matter
        ndc = clip[0][seen] / depth[seen] if seen.any() else np.array([-1.0, 1.0])
        middle = (ndc.min() + ndc.max()) / 2
        half = (ndc.max() - ndc.min()) / 2 + MARGIN
        wide = min(width, -(-round(half * width) // COLUMN_STEP) * COLUMN_STEP)
        left = round((middle + 1.0) / 2.0 * width) - wide // 2
        left = min(max(left, 0), width - wide)
        return left, left + wide

    def reach(self, pose: Pose, camera: Camera, size: tuple[int, int], scale: float) -> PixelRect:
        """The window's pixels a frame of ``pose`` at ``scale`` changes: the agent's rectangle
        drawn straight into the window, or the columns of the upscaled picture."""
        width, height = size
        if scale < 1.0 or not self.direct_at_full:
            left, right = self.columns(camera, size) if scale < 1.0 else (0, width)
            return PixelRect(left, 0, right, height)
        self.ctx.viewport = (0, 0, width, height)
        return self.renderer.screen_rect(pose, camera, aspect=width / max(height, 1))

    def draw(
        self,
        pose: Pose,
        camera: Camera,
        size: tuple[int, int],
        scale: float,
        *,
        output: moderngl.Framebuffer | None = None,
        clip: PixelRect | None = None,
    ) -> None:
        """Draw ``pose`` at ``scale`` into ``output`` (default: the window's framebuffer) of
        ``size``; with ``clip`` only its pixels change (it must hold :meth:`reach`'s)."""
        ctx = self.ctx
        output = output if output is not None else ctx.screen
        width, height = size
        aspect = width / max(height, 1)
        if scale >= 1.0 and self.direct_at_full:
            output.use()
            ctx.viewport = (0, 0, width, height)
            self.renderer.draw(pose, camera, aspect=aspect, clip=clip)
            return
        left, right = self.columns(camera, size) if scale < 1.0 else (0, width)
        inner = internal_size((right - left, height), scale)
        target, picture = self._picture(inner)
        target.use()
        ctx.viewport = (0, 0, *inner)
        cropped = ColumnCamera(
            camera.eye, camera.target, camera.fov_y, camera.near, camera.far,
            base=camera, left=2.0 * left / width - 1.0, right=2.0 * right / width - 1.0,
        )  # fmt: skip
        self.renderer.draw(pose, cropped, aspect=aspect)
        output.use()
        if clip is not None:
            ctx.scissor = clip.scissor
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.viewport = (left, 0, right - left, height)
        picture.use(location=0)
        self._vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        strip = 2 * (BACKGROUND_ROWS + 1)
        for start, stop in ((0, left), (right, width)):
            if stop > start:
                ctx.viewport = (start, 0, stop - start, height)
                self._background_vao.render(moderngl.TRIANGLE_STRIP, vertices=strip)
        ctx.viewport = (0, 0, width, height)
        ctx.scissor = None

    def draw_background(self, size: tuple[int, int], clip: PixelRect) -> None:
        """The background alone into the window's ``clip`` (where only the screens changed)."""
        ctx = self.ctx
        ctx.screen.use()
        ctx.viewport = (0, 0, *size)
        ctx.scissor = clip.scissor
        ctx.disable(moderngl.DEPTH_TEST)
        self._background_vao.render(moderngl.TRIANGLE_STRIP, vertices=2 * (BACKGROUND_ROWS + 1))
        ctx.scissor = None

    def _picture(self, size: tuple[int, int]) -> tuple[moderngl.Framebuffer, moderngl.Texture]:
        """The offscreen picture of ``size``, made once (a resized window drops the old ones)."""
        found = self._pictures.get(size)
        if found is not None:
            return found
        if len(self._pictures) >= 2 * len(LEVELS):
            self._release_pictures()
        picture = self.ctx.texture(size, 4)
        picture.filter = (moderngl.LINEAR, moderngl.LINEAR)
        picture.repeat_x = picture.repeat_y = False
        target = self.ctx.framebuffer([picture], self.ctx.depth_renderbuffer(size))
        self._pictures[size] = (target, picture)
        return target, picture

    def _release_pictures(self) -> None:
        for target, picture in self._pictures.values():
            if target.depth_attachment is not None:
                target.depth_attachment.release()
            target.release()
            picture.release()
        self._pictures.clear()

    def release(self) -> None:
        self._release_pictures()
        for resource in (self._vao, self._background_vao, self.program, self.background):
            resource.release()


def scaled_frame(
    scene: ScaledScene, pose: Pose, camera: Camera, size: tuple[int, int], scale: float
) -> np.ndarray:
    """One frame as the window would show it, read back offscreen: RGB [shape=(H, W, 3)],
    top row first (for pictures and tests; it makes a framebuffer each call)."""
    ctx = scene.ctx
    color, depth = ctx.renderbuffer(size, 4), ctx.depth_renderbuffer(size)
    output = ctx.framebuffer([color], depth)
    try:
        scene.draw(pose, camera, size, scale, output=output)
        data = output.read(components=3)
    finally:
        # moderngl rebinds the framebuffer in use after making one: never a deleted one
        ctx.detect_framebuffer(0).use()
        for resource in (output, color, depth):
            resource.release()
    return np.frombuffer(data, dtype=np.uint8).reshape(size[1], size[0], 3)[::-1]
