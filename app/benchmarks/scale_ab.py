"""The window's frames at the adaptive render scale and at full resolution, measured in turns.

The machine is shared, so the two are compared in alternating blocks of the same run (what
another process takes from one, it takes from both). Each block's first frame follows a switch
and is left out; the adaptive controller keeps its level between its blocks.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from statistics import median

import numpy as np

from app.render.scaled import ScaleController
from app.render.window import Window

BLOCKS = 6
"""Blocks per mode."""

SETTLE_FRAMES = 240
"""Frames for the adaptive scale to find its level before anything is measured (at most one
step per 30 frames, three levels, and the undoing of a step that did not help)."""


@dataclass(frozen=True, slots=True)
class ScaleComparison:
    """Frame-to-frame intervals (s) in each mode and the adaptive scale in its blocks."""

    adaptive: np.ndarray
    full: np.ndarray
    scales: tuple[float, ...]

    @staticmethod
    def fps(intervals: np.ndarray) -> float:
        """Median frames per second."""
        return 1.0 / float(np.median(intervals))

    @staticmethod
    def low_fps(intervals: np.ndarray) -> float:
        """The 1 % low: the 1st percentile of per-frame fps."""
        return 1.0 / float(np.percentile(intervals, 99))

    @property
    def scale(self) -> float:
        """The scale the adaptive controller settled on (median over its blocks)."""
        return float(median(self.scales))


def compare_scales(window: Window, step: Callable[[], None], frames: int) -> ScaleComparison:
    """Run ``step`` (one frame of the window's loop) ``frames`` times in each mode, in turns."""
    adaptive, full = window.scale, ScaleController((1.0,))
    for _ in range(SETTLE_FRAMES):
        step()
    intervals: dict[str, list[float]] = {"adaptive": [], "full": []}
    scales = []
    block = max(2, frames // BLOCKS)
    for _ in range(BLOCKS):
        for mode, controller in (("adaptive", adaptive), ("full", full)):
            window.scale = controller
            controller.restart()
            step()
            last = time.perf_counter()
            for _ in range(block):
                step()
                now = time.perf_counter()
                intervals[mode].append(now - last)
                last = now
            if controller is adaptive:
                scales.append(adaptive.scale)
    window.scale = adaptive
    return ScaleComparison(
        np.array(intervals["adaptive"]), np.array(intervals["full"]), tuple(scales)
    )
