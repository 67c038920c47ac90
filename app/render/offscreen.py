"""Headless rendering through an EGL context: frames as arrays, and contact sheets."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import moderngl
import numpy as np

from app.agent.model import AgentModel
from app.agent.pose import Pose
from app.errors import CommandError
from app.render.camera import Camera
from app.render.damage import PixelRect
from app.render.renderer import Renderer


def create_headless_context() -> moderngl.Context:
    """A standalone OpenGL 3.3+ context through EGL (no display server needed).

    Raises
    ------
    CommandError
        If no EGL context can be created (the message says which libraries are needed).
    """
    try:
        return moderngl.create_standalone_context(require=330, backend="egl")  # type: ignore[arg-type]
    except Exception as error:  # moderngl raises bare Exception for a missing EGL/driver
        raise CommandError(
            f"cannot create an EGL OpenGL context ({error}); install libegl-mesa0 and "
            "libgl1-mesa-dri"
        ) from None


class OffscreenRenderer:
    """Renders the agent into an offscreen framebuffer and reads the pixels back.

    Parameters
    ----------
    model : AgentModel
    size : (width, height)
    samples : int
        MSAA samples (0 = none; llvmpipe pays dearly for each one).
    ctx : moderngl.Context, optional
        Defaults to a new EGL context.
    """

    def __init__(
        self,
        model: AgentModel,
        size: tuple[int, int] = (1280, 720),
        *,
        samples: int = 0,
        ctx: moderngl.Context | None = None,
    ) -> None:
        self.ctx = ctx or create_headless_context()
        self.size = size
        self.renderer = Renderer(self.ctx, model)
        self._draw_target = self._framebuffer(samples)
        self._read_target = self._framebuffer(0) if samples else self._draw_target
        # what the last frame drew over the background (all of it before the first frame)
        self._drawn = PixelRect(0, 0, *size)

    def _framebuffer(self, samples: int) -> moderngl.Framebuffer:
        color = self.ctx.renderbuffer(self.size, 4, samples=samples)
        depth = self.ctx.depth_renderbuffer(self.size, samples=samples)
        return self.ctx.framebuffer([color], depth)

    def render(self, pose: Pose, camera: Camera) -> np.ndarray:
        """One frame as RGB bytes [shape=(height, width, 3)], top row first."""
        self.draw(pose, camera)
        return self.read()

    def draw(self, pose: Pose, camera: Camera) -> None:
        """Draw a frame; only the agent's rectangles of this frame and the last one change
        (the framebuffer is this renderer's own, so the rest is still background)."""
        self._draw_target.use()
        self.ctx.viewport = (0, 0, *self.size)
        aspect = self.size[0] / self.size[1]
        rect = self.renderer.screen_rect(pose, camera, aspect=aspect, flip_y=True)
        clip, self._drawn = rect.union(self._drawn), rect
        self.renderer.draw(pose, camera, aspect=aspect, flip_y=True, clip=clip)

    def read(self) -> np.ndarray:
        """The last frame as RGB bytes [shape=(height, width, 3)], top row first.

        A read-only view into the frame's RGBA pixels (reading four components skips Mesa's
        conversion; ``np.ascontiguousarray`` makes a packed copy where one is needed).
        """
        if self._read_target is not self._draw_target:
            self.ctx.copy_framebuffer(self._read_target, self._draw_target)
        width, height = self.size
        # drawn upside down, so GL's bottom-up rows come back top row first without a copy
        data = self._read_target.read(components=4)
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]

    def frames(self, poses: Sequence[Pose], camera: Camera) -> Iterator[np.ndarray]:
        for pose in poses:
            yield self.render(pose, camera)

    def release(self) -> None:
        self.renderer.release()
        if self.ctx.fbo in (self._draw_target, self._read_target):
            # Unbind first: a framebuffer deleted while bound leaves the context pointing at a
            # dead name, and the next framebuffer made in it fails (GL_INVALID_OPERATION).
            self.ctx.detect_framebuffer(0).use()
        for target in {self._draw_target, self._read_target}:
            target.release()


def contact_sheet(images: Sequence[np.ndarray], *, columns: int = 4, gap: int = 4) -> np.ndarray:
    """Tile equal-sized RGB images [shape=(H, W, 3)] row by row on a light background."""
    if not images:
        raise CommandError("a contact sheet needs at least one frame")
    height, width = images[0].shape[:2]
    columns = min(columns, len(images))
    rows = -(-len(images) // columns)
    sheet = np.full(
        (rows * height + (rows + 1) * gap, columns * width + (columns + 1) * gap, 3),
        245,
        dtype=np.uint8,
    )
    for i, image in enumerate(images):
        r, c = divmod(i, columns)
        top, left = gap + r * (height + gap), gap + c * (width + gap)
        sheet[top : top + height, left : left + width] = image
    return sheet
