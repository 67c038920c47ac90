"""The data model checks itself: every bad value raises SynthesisError quoting that value."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synthesis import (
    PAPER_COUNTS,
    PHONEMES,
    Animation,
    Channel,
    LaughRequest,
    Phoneme,
    Prosody,
    SynthesisError,
    Track,
    fit_prosody,
)
from synthesis.phonemes import normalize_label, phoneme_index


def test_the_fourteen_pseudo_phonemes_in_the_paper_order() -> None:
    assert len(PHONEMES) == 14
    assert PHONEMES[0] == "silence"
    assert PHONEMES[-1] == "vowel"
    assert set(PAPER_COUNTS) == set(PHONEMES)
    assert phoneme_index("a") == 11


@pytest.mark.parametrize(
    ("label", "canonical"), [("sil", "silence"), (" A ", "a"), ("", "silence")]
)
def test_label_aliases(label: str, canonical: str) -> None:
    assert normalize_label(label) == canonical
    assert Phoneme(label, 0.1).label == canonical


def test_unknown_label_is_quoted() -> None:
    with pytest.raises(SynthesisError, match=r"unknown pseudo-phoneme label \('giggle'\)"):
        Phoneme("giggle", 0.1)


@pytest.mark.parametrize("duration", [0.0, -0.2, math.nan, math.inf])
def test_phoneme_duration_must_be_positive(duration: float) -> None:
    with pytest.raises(SynthesisError, match=rf"duration={duration!r} must be > 0"):
        Phoneme("a", duration)


@pytest.mark.parametrize(
    ("rate", "pitch", "energy", "message"),
    [
        (0.0, [1.0], [1.0], "rate=0.0 must be > 0"),
        (math.nan, [1.0], [1.0], "rate=nan"),
        (100.0, [1.0, math.nan], [1.0, 1.0], r"pitch must be finite; value nan at index \(1,\)"),
        (100.0, [1.0], [math.inf], "energy must be finite"),
        (100.0, [1.0, 2.0], [1.0], r"same length \(2 != 1\)"),
        (100.0, [-1.0], [1.0], "pitch must be >= 0; value -1.0 at frame 0"),
        (100.0, [1.0], [-0.5], "energy must be >= 0"),
        (100.0, [[1.0]], [[1.0]], "1 dimension"),
    ],
)
def test_prosody_validation(rate: float, pitch: object, energy: object, message: str) -> None:
    with pytest.raises(SynthesisError, match=message):
        Prosody(rate, pitch, energy)  # type: ignore[arg-type]


def test_prosody_is_read_only() -> None:
    prosody = Prosody(100, np.array([100.0, 0.0]), np.array([0.01, 0.0]))
    assert prosody.duration == pytest.approx(0.02)
    assert prosody.voiced.tolist() == [True, False]
    with pytest.raises(ValueError, match="read-only"):
        prosody.pitch[0] = 1.0


def test_request_needs_phonemes() -> None:
    with pytest.raises(SynthesisError, match=r"at least one phoneme \(got 0\)"):
        LaughRequest(())


@pytest.mark.parametrize("intensity", [-0.1, 1.5, math.nan])
def test_request_intensity_in_unit_interval(intensity: float) -> None:
    with pytest.raises(SynthesisError, match=rf"intensity={intensity!r} must be in \[0, 1\]"):
        LaughRequest((Phoneme("a", 0.1),), intensity=intensity)


def test_request_longer_than_ten_minutes() -> None:
    with pytest.raises(SynthesisError, match=r"lasts 601\.0 s, longer than 600 s"):
        LaughRequest((Phoneme("a", 300.0), Phoneme("e", 301.0)))


def test_request_prosody_must_cover_the_phonemes() -> None:
    prosody = Prosody(100, np.zeros(10), np.zeros(10))
    with pytest.raises(SynthesisError, match=r"prosody covers 0\.100 s but the phonemes last"):
        LaughRequest((Phoneme("a", 0.2),), prosody=prosody)
    assert LaughRequest((Phoneme("a", 0.1),), prosody=prosody).prosody is prosody


def test_request_boundaries() -> None:
    request = LaughRequest((Phoneme("a", 0.1), Phoneme("sil", 0.25)))
    np.testing.assert_allclose(request.boundaries, [0.0, 0.1, 0.35])
    assert request.labels == ("a", "silence")
    assert request.duration == pytest.approx(0.35)


@pytest.mark.parametrize(
    ("intervals", "message"),
    [
        ([(0.0, 0.2, "a"), (0.1, 0.3, "e")], "segment 2 .* overlapping"),
        ([(0.0, 0.2, "a"), (0.3, 0.4, "e")], "gap before segment 2"),
        ([(0.1, 0.2, "a")], "gap before segment 1 .* not at 0"),
        ([(-0.1, 0.2, "a")], "before t = 0"),
        ([(0.0, 0.0, "a")], r"segment 1 \(0\.0000-0\.0000 s\): duration=0\.0 must be > 0"),
        ([(0.0, math.nan, "a")], "non-finite time"),
        ([(0.0, 0.2, "zz")], "unknown pseudo-phoneme"),
    ],
)
def test_from_intervals_rejects_bad_tilings(
    intervals: list[tuple[float, float, str]], message: str
) -> None:
    with pytest.raises(SynthesisError, match=message):
        LaughRequest.from_intervals(intervals)


def test_from_intervals_tolerates_rounding() -> None:
    request = LaughRequest.from_intervals([(0.0, 0.1, "a"), (0.1000001, 0.3, "e")])
    assert request.labels == ("a", "e")


@pytest.mark.parametrize(("frames", "note"), [(30, "padded by 0.050"), (40, "trimmed by 0.050")])
def test_fit_prosody_pads_and_trims(frames: int, note: str) -> None:
    prosody = Prosody(100, np.full(frames, 200.0), np.full(frames, 0.01))
    fitted, message = fit_prosody(prosody, 0.35)
    assert fitted.n_frames == 35
    assert note in message
    # Padding is unvoiced with the last energy held.
    if frames < 35:
        assert fitted.pitch[-1] == 0.0
        assert fitted.energy[-1] == 0.01


def test_fit_prosody_refuses_big_mismatches() -> None:
    prosody = Prosody(100, np.zeros(10), np.zeros(10))
    assert fit_prosody(prosody, 0.1) == (prosody, "")
    with pytest.raises(SynthesisError, match=r"mismatch \+0\.600 s exceeds 0\.5 s"):
        fit_prosody(prosody, 0.7)


@settings(max_examples=100, deadline=None)
@given(
    frames=st.integers(0, 200),
    duration=st.floats(0.01, 2.5),
)
def test_fit_prosody_covers_exactly_or_refuses(frames: int, duration: float) -> None:
    prosody = Prosody(100, np.full(frames, 150.0), np.full(frames, 0.02))
    try:
        fitted, _ = fit_prosody(prosody, duration)
    except SynthesisError:
        assert abs(round(duration * 100) - frames) / 100 > 0.5
    else:
        assert fitted.n_frames == round(duration * 100)
        LaughRequest((Phoneme("a", duration),), prosody=fitted)


def test_track_and_channel_validation() -> None:
    with pytest.raises(SynthesisError, match="channel name 'open jaw'"):
        Channel("open jaw", "MNS")
    with pytest.raises(SynthesisError, match=r"duplicate channel names \['a'\]"):
        Track.from_names(25, ["a", "a"], ["MNS", "MNS"], np.zeros((2, 2)))
    with pytest.raises(SynthesisError, match="values have 1 columns but there are 2 channels"):
        Track.from_names(25, ["a", "b"], ["MNS", "MNS"], np.zeros((2, 1)))
    with pytest.raises(SynthesisError, match=r"fps=0 must be in 1\.\.1000"):
        Track.from_names(0, ["a"], ["MNS"], np.zeros((2, 1)))
    with pytest.raises(SynthesisError, match="values must be finite"):
        Track.from_names(25, ["a"], ["MNS"], np.array([[np.nan]]))


def test_track_selection_and_stacking() -> None:
    track = Track.from_names(25, ["a", "b"], ["MNS", "rad"], np.arange(6.0).reshape(3, 2))
    assert track.duration == pytest.approx(0.12)
    assert track.column("b").tolist() == [1.0, 3.0, 5.0]
    assert track.select(["b"]).names == ("b",)
    with pytest.raises(SynthesisError, match="no channel named 'c'"):
        track.index("c")
    other = Track.from_names(25, ["c"], ["rad"], np.zeros((3, 1)))
    animation = Animation.stack(25, [track, other])
    assert animation.names == ("a", "b", "c")
    with pytest.raises(SynthesisError, match="differ in length"):
        Animation.stack(25, [track, Track.from_names(25, ["d"], ["rad"], np.zeros((4, 1)))])
    with pytest.raises(SynthesisError, match="fps"):
        Animation.stack(30, [track])
