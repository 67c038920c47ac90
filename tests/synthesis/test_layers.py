"""The Duchenne display and the laughing body the realizer lays over the corpus' models."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from synthesis.body.laughing import LAUGHING_BODY_CHANNELS, head_lift, laughing_body
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.io import read_request
from synthesis.layers import (
    DUCHENNE_CHANNELS,
    JAW_FLOOR,
    MOUTH_CHANNELS,
    activation,
    call_pulses,
    duchenne_face,
    duchenne_mouth,
)
from synthesis.model import LaughRequest, Phoneme
from synthesis.resources import ASSETS
from synthesis.voice import with_prosody

LAUGHS = ASSETS / "laughs"


def _laugh(name: str, intensity: float | None = None) -> LaughRequest:
    request = with_prosody(read_request(Path(LAUGHS / f"{name}.json")))
    if intensity is None:
        return request
    return LaughRequest(request.phonemes, prosody=request.prosody, intensity=intensity)


def _times(request: LaughRequest, fps: float = 25.0) -> np.ndarray:
    return np.arange(round(request.duration * fps)) / fps


def _column(values: np.ndarray, names: tuple[str, ...], name: str) -> np.ndarray:
    return values[:, names.index(name)]


def test_the_eyes_narrow_at_every_intensity_and_more_with_it() -> None:
    closing = {}
    for intensity in (0.3, 0.6, 1.0):
        request = _laugh("reaction-long", intensity)
        face = duchenne_face(request, _times(request))
        closing[intensity] = _column(face, DUCHENNE_CHANNELS, "close_t_l_eyelid").max()
    assert 0 < closing[0.3] < closing[0.6] < closing[1.0]


def test_the_display_holds_through_the_laugh_with_ramps() -> None:
    request = _laugh("reaction-long")
    times = _times(request)
    on = activation(request, times)
    assert on[0] == 0.0
    assert on[-1] < 0.05
    bout = (times > 0.3) & (times < request.duration - 0.7)
    assert on[bout].min() > 0.7
    raise_corner = _column(duchenne_face(request, times), DUCHENNE_CHANNELS, "raise_l_cornerlip")
    assert raise_corner[bout].min() > 0.6 * raise_corner.max()


def _lips(frames: int, **values: float) -> np.ndarray:
    lips = np.zeros((frames, len(LIP_JAW_CHANNELS)))
    for name, value in values.items():
        lips[:, LIP_JAW_CHANNELS.index(name)] = value
    return lips


def test_the_corner_pull_grows_with_the_jaw_and_wins_over_the_lips_pull_down() -> None:
    on = np.ones(3)
    closed = duchenne_mouth(_lips(3, open_jaw=JAW_FLOOR), on, 1.0)
    wide = duchenne_mouth(_lips(3, open_jaw=600.0, raise_l_cornerlip=-80.0), on, 1.0)
    lifted = _column(wide, MOUTH_CHANNELS, "raise_l_cornerlip")
    # the lips' own pull-down is cancelled, and the corners rise further as the jaw opens
    assert (lifted > 80.0 + _column(closed, MOUTH_CHANNELS, "raise_l_cornerlip")).all()
    # the lower lip's sides rise towards a smile's curve as its middle drops
    dropped = duchenne_mouth(_lips(3, open_jaw=600.0, raise_b_midlip=-300.0), on, 1.0)
    assert (_column(dropped, MOUTH_CHANNELS, "raise_b_lip_lm") > 50.0).all()


def test_the_jaw_stays_open_between_calls_only_while_the_laugh_is_on() -> None:
    on = np.array([0.0, 0.5, 1.0, 1.0])
    lips = _lips(4, open_jaw=10.0)
    lips[3, LIP_JAW_CHANNELS.index("open_jaw")] = 500.0
    floor = _column(duchenne_mouth(lips, on, 1.0), MOUTH_CHANNELS, "open_jaw")
    np.testing.assert_allclose(
        floor + 10.0 * (np.arange(4) < 3), [10.0, JAW_FLOOR / 2, JAW_FLOOR, 0.0]
    )
    assert floor[0] == 0.0
    assert floor[3] == 0.0  # a call opens the jaw further by itself: nothing added


def test_the_head_tilts_back_at_the_onset_of_strong_laughs_only() -> None:
    strong, mild = _laugh("reaction-long", 0.9), _laugh("reaction-long", 0.3)
    early = _times(strong) < 0.8
    assert np.degrees(head_lift(strong, _times(strong))[early].min()) < -7.0
    assert np.degrees(head_lift(mild, _times(mild))[early].min()) > -3.0


def test_the_shoulders_rise_with_each_call_and_with_the_inhalations() -> None:
    request = _laugh("demo-laugh")
    times = _times(request, 100.0)
    body = laughing_body(request, times)
    shoulders = _column(body, LAUGHING_BODY_CHANNELS, "l_sternoclavicular.roll")
    pulses = call_pulses(request, times)
    assert np.corrcoef(shoulders, pulses)[0, 1] > 0.7
    # an inhalation lifts the chest at the start and at the end: the spine extends (< 0)
    spine = _column(body, LAUGHING_BODY_CHANNELS, "vt3.pitch")
    assert spine[times < 0.3].min() < -0.005
    assert spine[times > request.duration - 0.3].min() < -0.005
    # the neck takes back the torso's extension: the head keeps the pitch it is given
    neck = _column(body, LAUGHING_BODY_CHANNELS, "vc4.pitch")
    torso = sum(
        _column(body, LAUGHING_BODY_CHANNELS, f"{j}.pitch") for j in ("vt3", "vt6", "vt10", "vl2")
    )
    np.testing.assert_allclose(neck, -torso, atol=1e-12)


@pytest.mark.parametrize("duration", [0.05, 0.3])
def test_a_very_short_laugh_gets_finite_layers(duration: float) -> None:
    request = with_prosody(LaughRequest((Phoneme("a", duration),), intensity=1.0))
    times = _times(request, 100.0)
    assert np.isfinite(duchenne_face(request, times)).all()
    assert np.isfinite(laughing_body(request, times)).all()
