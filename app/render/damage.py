"""Where on screen the agent can be: a frame redraws only that rectangle.

Outside the agent's rectangle a frame is background, the same every frame; a target that keeps
its pixels between frames (an offscreen framebuffer, or a window presented by copying a
sub-rectangle of its back buffer) needs only the union of this frame's rectangle and the
last one's redrawn. On llvmpipe that skips the background's pixels and the tiles they lie in.

The rectangle is conservative: linear-blend skinning puts every vertex inside the convex hull
of its joints' transformed boxes (the box of the rest vertices each joint moves, widened by
the face's current FAP deformation), and a perspective projection maps that hull into the
hull of the projected corners.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PAD = 2
"""Pixels added each side: rasterisation rules and rounding never reach further."""


@dataclass(frozen=True, slots=True)
class PixelRect:
    """Pixels ``x0 <= x < x1``, ``y0 <= y < y1`` of a framebuffer (GL's bottom-left origin)."""

    x0: int
    y0: int
    x1: int
    y1: int

    @property
    def empty(self) -> bool:
        return self.x1 <= self.x0 or self.y1 <= self.y0

    @property
    def scissor(self) -> tuple[int, int, int, int]:
        """As ``(x, y, width, height)`` for ``ctx.scissor`` or ``glXCopySubBufferMESA``."""
        return (self.x0, self.y0, max(0, self.x1 - self.x0), max(0, self.y1 - self.y0))

    @property
    def area(self) -> int:
        return 0 if self.empty else (self.x1 - self.x0) * (self.y1 - self.y0)

    def union(self, other: PixelRect) -> PixelRect:
        if other.empty:
            return self
        if self.empty:
            return other
        return PixelRect(
            min(self.x0, other.x0),
            min(self.y0, other.y0),
            max(self.x1, other.x1),
            max(self.y1, other.y1),
        )

    def minus(self, other: PixelRect) -> tuple[PixelRect, ...]:
        """This rectangle's pixels outside ``other``, as up to four disjoint rectangles."""
        cut = self.intersect(other)
        if cut.empty:
            return () if self.empty else (self,)
        pieces = (
            PixelRect(self.x0, self.y0, self.x1, cut.y0),
            PixelRect(self.x0, cut.y1, self.x1, self.y1),
            PixelRect(self.x0, cut.y0, cut.x0, cut.y1),
            PixelRect(cut.x1, cut.y0, self.x1, cut.y1),
        )
        return tuple(piece for piece in pieces if not piece.empty)

    def intersect(self, other: PixelRect) -> PixelRect:
        return PixelRect(
            max(self.x0, other.x0),
            max(self.y0, other.y0),
            min(self.x1, other.x1),
            min(self.y1, other.y1),
        )

    @staticmethod
    def of_viewport(viewport: tuple[int, int, int, int]) -> PixelRect:
        x, y, width, height = viewport
        return PixelRect(x, y, x + width, y + height)


class AgentBounds:
    """The screen rectangle a skinned, FAP-deformed mesh can cover.

    Parameters
    ----------
    positions : np.ndarray [shape=(N, 3)]
        Rest positions.
    joints, weights : np.ndarray [shape=(N, 4)]
        Skinning joints and weights of each vertex.
    deformed : np.ndarray [shape=(M,)]
        Vertices whose positions the FAPs move (their boxes widen with the deformation).
    n_joints : int
    """

    def __init__(
        self,
        positions: np.ndarray,
        joints: np.ndarray,
        weights: np.ndarray,
        deformed: np.ndarray,
        n_joints: int,
    ) -> None:
        used = weights > 0
        lows, highs, present = [], [], []
        for joint in range(n_joints):
            moved = (used & (joints == joint)).any(axis=1)
            if moved.any():
                lows.append(positions[moved].min(axis=0))
                highs.append(positions[moved].max(axis=0))
                present.append(joint)
        self.joints = np.array(present, dtype=np.int64)
        """[shape=(B,)] joints that move some vertex."""
        self.low, self.high = np.array(lows), np.array(highs)
        """[shape=(B, 3)] each joint's box of rest positions."""
        touched = np.zeros(n_joints, dtype=bool)
        touched[joints[deformed][used[deformed]]] = True
        self.deforming = touched[self.joints]
        """[shape=(B,)] the boxes of joints that move some FAP-deformed vertex."""
        self._corners = np.array(
            [[(i >> k) & 1 for k in range(3)] for i in range(8)], dtype=float
        )  # [8, 3] of 0/1: which end of each axis

    def rect(
        self,
        matrices: np.ndarray,
        view_projection: np.ndarray,
        viewport: tuple[int, int, int, int],
        face: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> PixelRect:
        """The pixels of ``viewport`` the mesh can cover (the whole viewport where some box
        reaches behind the camera).

        Parameters
        ----------
        matrices : np.ndarray [shape=(J, 4, 4)]
            This frame's skinning matrices.
        view_projection : np.ndarray [shape=(4, 4)]
        viewport : (x, y, width, height)
        face : (low, high) of np.ndarray [shape=(3,)], optional
            The box of the FAP-deformed vertices' current positions.
        """
        low, high = self.low, self.high
        if face is not None:
            low = np.where(self.deforming[:, None], np.minimum(low, face[0]), low)
            high = np.where(self.deforming[:, None], np.maximum(high, face[1]), high)
        corners = low[:, None, :] + self._corners[None] * (high - low)[:, None, :]
        homogeneous = np.concatenate([corners, np.ones((*corners.shape[:2], 1))], axis=2)
        transform = view_projection @ matrices[self.joints].astype(float)  # [B, 4, 4]
        clip = np.einsum("bij,bkj->bki", transform, homogeneous).reshape(-1, 4)
        whole = PixelRect.of_viewport(viewport)
        if (clip[:, 3] <= 1e-6).any():
            return whole
        ndc = clip[:, :2] / clip[:, 3:]
        x, y, width, height = viewport
        left, bottom = ndc.min(axis=0)
        right, top = ndc.max(axis=0)
        found = PixelRect(
            int(np.floor(x + (left + 1.0) * 0.5 * width)) - PAD,
            int(np.floor(y + (bottom + 1.0) * 0.5 * height)) - PAD,
            int(np.ceil(x + (right + 1.0) * 0.5 * width)) + PAD,
            int(np.ceil(y + (top + 1.0) * 0.5 * height)) + PAD,
        )
        return found.intersect(whole)
