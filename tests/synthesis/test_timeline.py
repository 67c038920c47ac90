"""Composing performances on one clock."""

from __future__ import annotations

import numpy as np
import pytest

from synthesis import SynthesisError
from synthesis.expressions import smile
from synthesis.idle import IdleMotion
from synthesis.speech import speech_motion
from synthesis.timeline import compose


def test_placements_land_at_their_times_over_idle_motion() -> None:
    talk = speech_motion([("a", 0.0, 0.3), ("m", 0.3, 0.4)], fps=25.0)
    grin = smile("amused", fps=25.0)
    animation = compose([(0.5, talk), (1.0, grin)], fps=25.0, duration=5.0, idle=IdleMotion(1))
    assert animation.n_frames == 125
    jaw = animation.column("open_jaw")
    assert np.abs(jaw[:12]).max() == 0  # nothing before the speech starts
    assert jaw[15] > 100
    corner = animation.column("raise_l_cornerlip")
    assert corner[25] == pytest.approx(0.0, abs=1e-6)
    assert corner[25 + 30] > 150
    assert np.ptp(animation.column("head_yaw")[100:]) > 0  # idle goes on after the smile


def test_overlapping_tracks_add_and_eyelids_take_the_maximum() -> None:
    grin = smile("amused", fps=10.0)
    both = compose([(0.0, grin), (0.0, grin)], fps=10.0)
    np.testing.assert_allclose(
        both.column("raise_l_cornerlip"), 2 * grin.column("raise_l_cornerlip")
    )
    np.testing.assert_allclose(both.column("close_b_l_eyelid"), grin.column("close_b_l_eyelid"))


def test_a_track_at_another_rate_is_refused() -> None:
    with pytest.raises(SynthesisError, match="fps 50"):
        compose([(0.0, smile("polite", fps=50.0))], fps=25.0)
