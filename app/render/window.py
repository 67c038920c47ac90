"""The agent in a glfw window: vsync, resizing, fullscreen, Esc quits.

The main loop is short: ask the injected clock for the time, pick the pose, draw, swap. The
agent is drawn at the internal resolution its :class:`~app.render.scaled.ScaleController` picks
from the frame times on that clock (or at a fixed ``render_scale``) and upscaled to the window.
Where the display can show a part of the back buffer (:mod:`app.render.present`), a frame
redraws and shows only :attr:`Window.damage`: the agent's rectangles of this frame and the last
(:mod:`app.render.damage`) and what :meth:`Window.redraw` adds, or the whole window after a
resize, an expose or :meth:`Window.redraw_all`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import Pose, PoseTrack
from app.errors import CommandError
from app.render.camera import Camera
from app.render.clock import Clock
from app.render.damage import PixelRect
from app.render.present import SubBufferCopy
from app.render.renderer import Renderer
from app.render.scaled import ScaleController, ScaledScene


@dataclass(frozen=True, slots=True)
class WindowOptions:
    size: tuple[int, int] = (1280, 720)
    fullscreen: bool = False
    vsync: bool = True
    title: str = "laughlab"
    linger: float = 0.5
    """Seconds the last frame stays after the performance ends."""
    render_scale: float | None = None
    """The agent's internal resolution as a share of the window's (None: adaptive, kept
    within the 60 fps budget by :class:`~app.render.scaled.ScaleController`)."""


class Window:
    """A glfw window with a moderngl context and the agent's renderer."""

    def __init__(self, model: AgentModel, options: WindowOptions) -> None:
        import glfw
        import moderngl

        if not glfw.init():
            raise CommandError("cannot open a window: glfw found no display (is DISPLAY set?)")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        monitor = glfw.get_primary_monitor() if options.fullscreen else None
        width, height = options.size
        if monitor is not None:
            mode = glfw.get_video_mode(monitor)
            width, height = mode.size.width, mode.size.height
        self.handle = glfw.create_window(width, height, options.title, monitor, None)
        if not self.handle:
            glfw.terminate()
            raise CommandError("cannot open a window: no OpenGL 3.3 context on this display")
        glfw.make_context_current(self.handle)
        glfw.swap_interval(1 if options.vsync else 0)
        glfw.set_key_callback(self.handle, self._on_key)
        glfw.set_window_refresh_callback(self.handle, lambda _window: self.redraw_all())
        self.ctx = moderngl.create_context()
        self.partial = SubBufferCopy.find(self.handle, vsync=options.vsync)
        """Shows a rectangle of the back buffer, keeping it (None: frames are whole, swapped)."""
        self.damage: tuple[PixelRect, ...] = (PixelRect(0, 0, width, height),)
        """What this frame redraws and shows: disjoint rectangles, the agent's first."""
        self._whole = True  # the next frame must be whole
        self._reached = PixelRect(0, 0, 0, 0)  # the agent's rectangle in the last frame
        self._extra = PixelRect(0, 0, 0, 0)  # more to redraw in the next frame
        self._size = (width, height)
        self.renderer = Renderer(self.ctx, model)
        self.scene = ScaledScene(self.ctx, self.renderer)
        fixed = options.render_scale
        self.scale = (
            ScaleController(probe=options.vsync) if fixed is None else ScaleController((fixed,))
        )

    def _on_key(self, window: Any, key: int, _scancode: int, action: int, _mods: int) -> None:
        import glfw

        if key == glfw.KEY_ESCAPE and action == glfw.PRESS:
            glfw.set_window_should_close(window, True)

    @property
    def framebuffer_size(self) -> tuple[int, int]:
        import glfw

        width, height = glfw.get_framebuffer_size(self.handle)
        return int(width), int(height)

    def should_close(self) -> bool:
        import glfw

        return bool(glfw.window_should_close(self.handle))

    def draw(self, track: PoseTrack, seconds: float, camera: Camera) -> None:
        self.draw_pose(track.at(seconds), camera, seconds)

    def redraw_all(self) -> None:
        """Draw and show the whole of the next frame."""
        self._whole = True

    def redraw(self, rect: PixelRect) -> None:
        """Draw and show ``rect`` too in the next frame (what is drawn over the agent changed
        there)."""
        self._extra = self._extra.union(rect)

    def draw_pose(self, pose: Pose, camera: Camera, now: float) -> None:
        """Draw the agent in ``pose`` filling the window; ``now`` (the loop's clock, s) times
        the frames for the scale controller. Sets :attr:`damage`, where anything drawn over
        the agent must be drawn again."""
        size, scale = self.framebuffer_size, self.scale.update(now)
        whole = PixelRect(0, 0, *size)
        if size != self._size or self.partial is None:
            self._whole, self._size = True, size
        reached = self.scene.reach(pose, camera, size, scale)
        agent = reached.union(self._reached).intersect(whole)
        self._reached = reached
        if self._whole:
            self.damage = (whole,)
            self.scene.draw(pose, camera, size, scale)
            return
        self.damage = (agent, *self._extra.intersect(whole).minus(agent))
        self.scene.draw(pose, camera, size, scale, clip=agent)
        for piece in self.damage[1:]:  # changed screens beside the agent: their background
            self.scene.draw_background(size, piece)

    def swap(self) -> None:
        """Show the frame: the damage where the display can, else a swap."""
        import glfw

        if self.partial is not None:
            for rect in self.damage:
                self.partial(rect)
        else:
            glfw.swap_buffers(self.handle)
        self._whole, self._extra = False, PixelRect(0, 0, 0, 0)
        glfw.poll_events()

    def screenshot(self) -> np.ndarray:
        """The back buffer as RGB [shape=(H, W, 3)], top row first (call before ``swap``)."""
        width, height = self.framebuffer_size
        data = self.ctx.screen.read(components=3)
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1]

    def close(self) -> None:
        import glfw

        self.scene.release()
        self.renderer.release()
        glfw.destroy_window(self.handle)
        glfw.terminate()


def play(
    window: Window,
    track: PoseTrack,
    clock: Clock,
    camera: Camera,
    *,
    linger: float = 0.5,
    on_frame: Callable[[int, float], None] | None = None,
) -> int:
    """Show ``track`` until it ends (plus ``linger`` s) or the window closes.

    Returns the number of frames drawn.
    """
    drawn = 0
    while not window.should_close():
        seconds = clock.now()
        if seconds > track.duration + linger:
            break
        window.draw(track, seconds, camera)
        if on_frame is not None:
            on_frame(drawn, seconds)
        window.swap()
        drawn += 1
    return drawn
