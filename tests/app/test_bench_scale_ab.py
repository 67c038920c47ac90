"""The benchmark's A/B of the adaptive render scale against full resolution, in turns."""

from __future__ import annotations

from typing import cast

import numpy as np

from app.benchmarks.scale_ab import BLOCKS, SETTLE_FRAMES, ScaleComparison, compare_scales
from app.render.scaled import ScaleController
from app.render.window import Window


class FakeWindow:
    """What :func:`compare_scales` touches: the window's scale controller."""

    def __init__(self) -> None:
        self.scale = ScaleController()


def test_the_modes_take_turns_and_the_adaptive_controller_is_put_back() -> None:
    window = FakeWindow()
    adaptive = window.scale
    seen: list[ScaleController] = []
    measured = compare_scales(cast(Window, window), lambda: seen.append(window.scale), 60)
    assert window.scale is adaptive
    assert len(measured.adaptive) == len(measured.full) == 60
    assert len(measured.scales) == BLOCKS
    block = seen[SETTLE_FRAMES:]
    turns = [controller is adaptive for controller in block[:: 60 // BLOCKS + 1]]
    assert turns == [True, False] * BLOCKS
    assert {c.levels for c in block if c is not adaptive} == {(1.0,)}


def test_fps_and_the_one_percent_low() -> None:
    intervals = np.full(200, 1 / 60)
    intervals[:4] = 1 / 20  # 2 % of the frames slow: the 1 % low is theirs
    assert round(ScaleComparison.fps(intervals)) == 60
    assert round(ScaleComparison.low_fps(intervals)) == 20
    assert ScaleComparison(intervals, intervals, (0.7, 0.85, 0.85)).scale == 0.85
