"""The render scale's controller: pure logic over the frame times of a fake clock."""

from __future__ import annotations

import itertools
from collections.abc import Callable

import pytest

from app.errors import CommandError
from app.render.scaled import LEVELS, PROBE_WINDOWS, WINDOW_FRAMES, ScaleController, check_scale


class FrameClock:
    """Frame start times with chosen intervals, fed to ``controller`` (from its first frame,
    so that each :meth:`run` of whole windows ends with a decision)."""

    def __init__(self, controller: ScaleController) -> None:
        self.controller, self.t = controller, 0.0
        self.scale = controller.update(self.t)

    def run(self, interval: float | Callable[[float], float], windows: int = 1) -> list[float]:
        """``windows`` decision windows of frames, each ``interval`` s long (or as long as
        ``interval(scale)`` at the scale the controller gave it); the scale of each frame."""
        scales = []
        for _ in range(windows * self.controller.frames):
            scales.append(self.scale)
            self.t += interval(self.scale) if callable(interval) else interval
            self.scale = self.controller.update(self.t)
        return scales


def cost(*, fixed: float, fill: float) -> Callable[[float], float]:
    """Frame times that shrink with the pixels drawn."""
    return lambda scale: fixed + fill * scale**2


def test_starts_at_full_resolution_and_steps_down_one_level_per_window() -> None:
    controller = ScaleController()
    clock = FrameClock(controller)
    assert controller.scale == 1.0
    assert set(clock.run(0.030)) == {1.0}  # a whole window before the first step
    assert controller.scale == LEVELS[1]
    for expected in LEVELS[2:]:
        clock.run(cost(fixed=0.012, fill=0.018))
        assert controller.scale == expected
    clock.run(cost(fixed=0.012, fill=0.018), windows=5)  # still slow at 0.7 (20.8 ms)
    assert controller.scale == LEVELS[-1]  # never below the floor


def test_fast_frames_stay_at_full_resolution() -> None:
    controller = ScaleController()
    clock = FrameClock(controller)
    assert set(clock.run(0.010, windows=10)) == {1.0}


def test_steps_back_up_only_with_room_and_never_flickers() -> None:
    controller = ScaleController()
    clock = FrameClock(controller)
    # slow for 1.0 (21.5 ms) and 0.85 (18.6 ms), fine at 0.7 (16.1 ms)
    load = {"fixed": 0.011, "fill": 0.0105}
    scales = []
    for _ in range(20):
        scales += clock.run(cost(**load))
    assert controller.scale == 0.7
    changes = sum(a != b for a, b in itertools.pairwise(scales))
    assert changes == 2  # down twice, then settled: no flicker
    # the other work eases a little: 0.85 would now fit, but not with room to spare
    load = {"fixed": 0.008, "fill": 0.0105}
    clock.run(cost(**load), windows=10)
    assert controller.scale == 0.7
    # it eases a lot: one level up per window, back to full resolution
    load = {"fixed": 0.003, "fill": 0.004}
    clock.run(cost(**load))
    assert controller.scale == 0.85
    clock.run(cost(**load))
    assert controller.scale == 1.0


def test_a_smaller_picture_that_is_slower_is_undone_and_held() -> None:
    """Where the upscale costs more than the smaller picture saves, stay at 1.0."""
    controller = ScaleController()
    clock = FrameClock(controller)
    upscale_dear = lambda scale: 0.025 + (0.004 if scale < 1.0 else 0.0)  # noqa: E731
    scales = clock.run(upscale_dear, windows=2)
    assert controller.scale == 1.0  # tried, slower, undone
    assert 0.85 in scales
    tried = clock.run(upscale_dear, windows=PROBE_WINDOWS + 2)
    assert tried.count(0.85) == WINDOW_FRAMES  # one more try after the hold
    tried = clock.run(upscale_dear, windows=2 * PROBE_WINDOWS)
    assert 0.85 not in tried[: (2 * PROBE_WINDOWS - 2) * WINDOW_FRAMES]  # held twice as long


def test_a_smaller_picture_that_is_merely_no_faster_is_kept() -> None:
    controller = ScaleController()
    clock = FrameClock(controller)
    clock.run(0.025, windows=5)
    assert controller.scale == LEVELS[-1]


def test_vsync_probes_upward_and_backs_off_when_too_slow() -> None:
    controller = ScaleController(probe=True)
    clock = FrameClock(controller)
    clock.run(0.033)
    clock.run(1 / 60)  # 0.85 holds the refresh
    assert controller.scale == 0.85
    # on time at the refresh: the controller cannot see room, so after a while it tries 1.0
    clock.run(1 / 60, windows=PROBE_WINDOWS - 2)
    assert controller.scale == 0.85
    clock.run(1 / 60)
    assert controller.scale == 1.0
    clock.run(0.033)  # too slow there: back down
    assert controller.scale == 0.85
    clock.run(1 / 60, windows=2 * PROBE_WINDOWS - 1)
    assert controller.scale == 0.85  # the next try waits twice as long
    clock.run(1 / 60)
    assert controller.scale == 1.0


def test_stalls_and_restarts_are_not_frames() -> None:
    controller = ScaleController()
    clock = FrameClock(controller)
    clock.run(2.0, windows=3)  # a session loading its media between frames
    assert controller.scale == 1.0
    clock.run(0.010)
    controller.restart()
    clock.t += 0.5  # a pause the loop announced
    clock.run(0.010)
    assert controller.scale == 1.0


def test_one_level_is_a_fixed_scale() -> None:
    controller = ScaleController((0.7,))
    clock = FrameClock(controller)
    assert set(clock.run(0.050, windows=3)) == {0.7}


@pytest.mark.parametrize("levels", [(), (1.0, 0.7, 0.85), (1.2, 0.7), (0.7, 0.0)])
def test_bad_levels_are_refused(levels: tuple[float, ...]) -> None:
    with pytest.raises(CommandError, match="render scale levels"):
        ScaleController(levels)


@pytest.mark.parametrize("scale", [0.0, 0.2, 1.5, -1.0])
def test_a_fixed_scale_out_of_range_is_refused(scale: float) -> None:
    with pytest.raises(CommandError, match=f"--render-scale={scale}"):
        check_scale(scale)
    assert check_scale(0.7) == 0.7
