"""Torso and shoulders: PD controllers from head pitch, Perlin noise, the live controller."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from synthesis import SynthesisError
from synthesis.body import (
    CLAVICLE_WEIGHTS,
    DEFAULT_GAINS,
    TORSO_WEIGHTS,
    BodyController,
    PDGains,
    PerlinNoise1D,
    perlin_1d,
    torso_and_shoulders,
)
from synthesis.faps import AXES, TORSO_JOINTS, body_channels
from synthesis.model import Track

RATES = [10.0, 25.0, 60.0, 120.0]
QUIET = PDGains(noise_amplitude=0.0, noise_relative=0.0)


def torso_total(track: Track, axis: str = "pitch") -> np.ndarray:
    return sum(track.column(f"{joint}.{axis}") for joint in TORSO_JOINTS)  # type: ignore[return-value]


def clavicle(track: Track) -> np.ndarray:
    return track.column("l_sternoclavicular.roll")


def laugh_pitch(rng: np.random.Generator, fps: float, seconds: float = 4.0) -> np.ndarray:
    """Head pitch like a laugh: calls tilting the head back at ~4.5 Hz, a slow drift."""
    t = np.arange(round(seconds * fps)) / fps
    calls = -0.04 * np.maximum(0.0, np.sin(2 * np.pi * 4.5 * t)) ** 2
    drift = 0.02 * np.sin(2 * np.pi * 0.3 * t + rng.uniform(0, 2 * np.pi))
    return calls + drift


@pytest.mark.parametrize("fps", RATES)
def test_torso_step_response_is_stable_without_overshoot(fps: float) -> None:
    head = np.where(np.arange(round(3 * fps)) >= round(0.5 * fps), 0.2, 0.0)
    total = torso_total(torso_and_shoulders(head, fps=fps, gains=QUIET))
    target = QUIET.torso_share * 0.2
    assert np.all(np.diff(total) >= -1e-15)
    assert total.max() <= target * (1 + 1e-12)
    assert total[-1] == pytest.approx(target, rel=1e-4)


@pytest.mark.parametrize("fps", RATES)
def test_step_response_samples_the_continuous_critically_damped_curve(fps: float) -> None:
    head = np.where(np.arange(round(2 * fps)) >= round(0.5 * fps), 0.2, 0.0)
    total = torso_total(torso_and_shoulders(head, fps=fps, gains=QUIET))
    omega = math.sqrt(QUIET.torso_kp)
    onset = round(0.5 * fps) - 1  # the target is held over the frame that ends at the step
    elapsed = np.maximum(0.0, np.arange(head.size) - onset) / fps
    expected = QUIET.torso_share * 0.2 * (1 - (1 + omega * elapsed) * np.exp(-omega * elapsed))
    np.testing.assert_allclose(total, expected, atol=1e-12)


@pytest.mark.parametrize("fps", RATES)
def test_shoulders_rise_with_head_pulses_and_settle(fps: float) -> None:
    n = round(3 * fps)
    head = np.zeros(n)
    head[round(0.5 * fps) : round(0.7 * fps)] = -0.05  # one quick tilt back and return
    raised = clavicle(torso_and_shoulders(head, fps=fps, gains=QUIET))
    assert np.all(raised >= -1e-15)
    assert raised.max() > 0.0
    assert abs(raised[-1]) < 1e-3 * raised.max()
    np.testing.assert_allclose(
        torso_and_shoulders(head, fps=fps, gains=QUIET).column("r_acromioclavicular.roll"),
        raised * CLAVICLE_WEIGHTS["r_acromioclavicular"] / CLAVICLE_WEIGHTS["l_sternoclavicular"],
    )


@pytest.mark.parametrize("fps", RATES)
def test_output_stays_bounded_for_any_head_motion(rng: np.random.Generator, fps: float) -> None:
    head = rng.uniform(-0.3, 0.3, size=round(5 * fps))
    track = torso_and_shoulders(head, fps=fps)
    assert np.all(np.isfinite(track.values))
    bound = DEFAULT_GAINS.torso_share * 0.3 * (1 + DEFAULT_GAINS.noise_relative)
    assert np.abs(torso_total(track)).max() <= bound + 1e-12
    assert np.abs(torso_total(track, "yaw")).max() <= DEFAULT_GAINS.noise_amplitude + 1e-12


@pytest.mark.parametrize("fps", [25.0, 60.0])
def test_live_controller_matches_the_offline_result_exactly(
    rng: np.random.Generator, fps: float
) -> None:
    head = laugh_pitch(rng, fps, seconds=12.0) + rng.normal(0, 0.002, size=round(12 * fps))
    offline = torso_and_shoulders(head, fps=fps, seed=9).values
    controller = BodyController(fps=fps, seed=9)
    live = np.array([controller.step(value) for value in head])
    assert controller.frame == head.size
    np.testing.assert_array_equal(live, offline)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_torso_never_bends_against_the_head(rng: np.random.Generator, sign: float) -> None:
    head = sign * np.abs(laugh_pitch(rng, 25.0, seconds=20.0))
    track = torso_and_shoulders(head, fps=25.0, seed=2)
    for joint in TORSO_JOINTS:
        pitch = track.column(f"{joint}.pitch")
        assert np.all(sign * pitch >= 0.0), joint
        assert np.abs(pitch).max() > 0.0


def test_torso_moves_with_the_head(rng: np.random.Generator) -> None:
    head = laugh_pitch(rng, 25.0, seconds=20.0)
    total = torso_total(torso_and_shoulders(head, fps=25.0))
    # The torso (1.5 Hz) cannot follow each 4.5 Hz call but follows the head's posture.
    assert np.corrcoef(head, total)[0, 1] > 0.5


def test_channels_weights_and_neck_compensation(rng: np.random.Generator) -> None:
    track = torso_and_shoulders(laugh_pitch(rng, 30.0), fps=30.0)
    assert track.names == body_channels()
    assert all(c.unit == "rad" for c in track.channels)
    for joint in ("skullbase", "l_shoulder", "r_shoulder"):
        for axis in AXES:
            assert np.all(track.column(f"{joint}.{axis}") == 0.0)
    for axis in AXES:
        total = torso_total(track, axis)
        np.testing.assert_allclose(track.column(f"vc4.{axis}"), -total, atol=1e-15)
        for joint, weight in TORSO_WEIGHTS.items():
            np.testing.assert_allclose(track.column(f"{joint}.{axis}"), weight * total, atol=1e-15)
    assert sum(TORSO_WEIGHTS.values()) == pytest.approx(1.0)
    assert (
        TORSO_WEIGHTS["vt3"] > TORSO_WEIGHTS["vt6"] > TORSO_WEIGHTS["vt10"] > TORSO_WEIGHTS["vl2"]
    )
    assert np.abs(torso_total(track, "roll")).max() > 0.0  # the Perlin sway


def test_empty_head_track_gives_an_empty_body_track() -> None:
    assert torso_and_shoulders(np.zeros(0), fps=25.0).values.shape == (0, 36)


def test_bad_input_is_refused() -> None:
    with pytest.raises(SynthesisError, match="fps=0"):
        torso_and_shoulders(np.zeros(5), fps=0)
    with pytest.raises(SynthesisError, match="finite 1-D"):
        torso_and_shoulders(np.array([0.0, np.nan]), fps=25)
    with pytest.raises(SynthesisError, match="finite 1-D"):
        torso_and_shoulders(np.zeros((3, 2)), fps=25)
    with pytest.raises(SynthesisError, match="head pitch"):
        BodyController(fps=25).step(math.inf)
    with pytest.raises(SynthesisError, match="under-damped"):
        PDGains(torso_kp=100.0, torso_kd=5.0)
    with pytest.raises(SynthesisError, match="noise_relative"):
        PDGains(noise_relative=1.5)


def test_gains_round_trip_through_an_npz(tmp_path: Path) -> None:
    gains = PDGains(torso_share=0.5, shoulder_gain=0.08)
    path = tmp_path / "gains.npz"
    np.savez(path, **gains.to_arrays())
    with np.load(path, allow_pickle=False) as data:
        assert PDGains.from_arrays(dict(data)) == gains
    with pytest.raises(SynthesisError, match="lack"):
        PDGains.from_arrays({"torso_kp": np.array(1.0)})


def test_perlin_noise_is_continuous_bounded_and_seeded() -> None:
    x = np.linspace(-40.0, 300.0, 340_001)
    noise = perlin_1d(x, seed=3)
    assert np.abs(noise).max() <= 1.0
    assert np.abs(noise).max() > 0.3
    assert np.abs(np.diff(noise)).max() <= 5.0 * (x[1] - x[0])  # slope of 2 (g0 ± g1) bound
    np.testing.assert_array_equal(noise, PerlinNoise1D(3)(x))
    assert not np.array_equal(noise, perlin_1d(x, seed=4))
    np.testing.assert_allclose(perlin_1d(np.arange(-5.0, 5.0), seed=3), 0.0, atol=1e-15)
    np.testing.assert_allclose(perlin_1d(x[:1000] + 256, seed=3), noise[:1000], atol=1e-12)
