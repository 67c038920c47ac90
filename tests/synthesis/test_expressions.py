"""Smiles, idle motion and speech lip motion."""

from __future__ import annotations

import numpy as np
import pytest

from synthesis import SynthesisError
from synthesis.expressions import SMILE_CHANNELS, smile
from synthesis.idle import IDLE_CHANNELS, IdleMotion
from synthesis.speech import speech_motion, viseme_class


def test_amused_smile_is_a_duchenne_smile_and_polite_is_not() -> None:
    polite, amused = smile("polite", fps=50), smile("amused", fps=50)
    assert amused.duration > polite.duration
    for name in ("raise_l_cornerlip", "raise_r_cornerlip"):
        assert amused.column(name).max() > polite.column(name).max() > 50
    assert polite.column("lift_l_cheek").max() == 0
    assert amused.column("lift_l_cheek").max() > 100
    assert amused.column("close_b_l_eyelid").max() > 100  # eye squint
    assert polite.column("open_jaw").max() == 0  # mouth closed


@pytest.mark.parametrize("fps", [10.0, 25.0, 60.0, 120.0])
def test_smile_starts_and_ends_neutral_and_is_smooth(fps: float) -> None:
    track = smile("amused", fps=fps, duration=2.0)
    assert track.n_frames == round(2.0 * fps)
    assert track.names == SMILE_CHANNELS
    corner = track.column("raise_l_cornerlip")
    assert corner[0] == pytest.approx(0.0, abs=1e-9)
    assert corner[-1] < 0.05 * corner.max()
    assert np.abs(np.diff(corner)).max() < corner.max() * 6.0 / fps


def test_smile_intensity_scales_and_bad_values_are_refused() -> None:
    half = smile("polite", fps=25, intensity=0.5).column("raise_l_cornerlip").max()
    full = smile("polite", fps=25, intensity=1.0).column("raise_l_cornerlip").max()
    assert half == pytest.approx(full / 2)
    with pytest.raises(SynthesisError, match="'smirk'"):
        smile("smirk", fps=25)  # type: ignore[arg-type]
    with pytest.raises(SynthesisError, match=r"intensity=1\.5"):
        smile("amused", fps=25, intensity=1.5)


def test_idle_blinks_at_human_rates_and_never_freezes() -> None:
    idle = IdleMotion(seed=3)
    track = idle.track(120.0, fps=50)
    lid = track.column("close_t_l_eyelid")
    closed = lid > 900
    blinks = int(np.sum(closed[1:] & ~closed[:-1]))
    assert 20 <= blinks <= 50  # 10–25 blinks per minute
    head = track.values[:, [IDLE_CHANNELS.index(c) for c in ("head_pitch", "head_yaw")]]
    assert np.all(np.ptp(head.reshape(-1, 50, 2), axis=1) > 0)  # every second moves
    assert np.abs(head).max() < np.radians(3)
    breath = track.column("l_sternoclavicular.roll")
    assert breath.max() > 0.005


def test_idle_is_a_pure_function_of_time() -> None:
    idle = IdleMotion(seed=5)
    times = np.array([200.0, 3.1, 59.99, 60.01, 0.0])
    first = idle.sample(times)
    again = IdleMotion(seed=5).sample(times[::-1])[::-1]
    np.testing.assert_allclose(first, again)
    assert not np.allclose(IdleMotion(seed=6).sample(times), first)


@pytest.mark.parametrize(
    ("symbol", "kind"),
    [
        *[("p", "bilabial"), ("m", "bilabial"), ("f", "labiodental"), ("a", "open")],
        *[("i", "spread"), ("u", "close_rounded"), ("O", "rounded"), ("_:", "rest")],
        *[("@", "mid"), ("#", "mid")],
    ],
)
def test_viseme_classes(symbol: str, kind: str) -> None:
    assert viseme_class(symbol) == kind


def test_speech_closes_lips_on_bilabials_and_opens_on_vowels() -> None:
    phones = [("_", 0.0, 0.2), ("m", 0.2, 0.3), ("a", 0.3, 0.5), ("p", 0.5, 0.58), ("a", 0.58, 0.8)]
    track = speech_motion(phones, fps=100, duration=1.0)
    jaw = track.column("open_jaw")
    lower_lip = track.column("raise_b_midlip")
    assert jaw[40] > 250  # middle of the first /a/
    assert jaw[54] < jaw[40] - 100  # /p/ closes
    assert lower_lip[54] > lower_lip[40] + 100
    assert abs(jaw[5]) < 30  # rest before speech
    assert np.abs(np.diff(jaw)).max() < 60  # coarticulated, no jumps


def test_speech_rejects_bad_times() -> None:
    with pytest.raises(SynthesisError, match=r"phone 0 \('a'\) has bad times"):
        speech_motion([("a", 0.5, 0.2)], fps=25)
