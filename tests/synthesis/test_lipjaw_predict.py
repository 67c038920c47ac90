"""Lip/jaw synthesis from a model trained on a small simulated corpus: frames, smoothing, MLPG."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from synthesis import LaughRequest, Phoneme, Prosody, SynthesisError
from synthesis.corpus import open_corpus, simulate_corpus
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.lipjaw import LipJawModel
from synthesis.lipjaw.smoothing import ARTICULATOR_SECONDS, critically_damped
from synthesis.voice import natural_prosody

FRAME_RATES = (10.0, 25.0, 60.0, 120.0)


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate_corpus(tmp_path_factory.mktemp("lipjaw") / "small", episodes=12, subjects=2)


@pytest.fixture(scope="module")
def model(corpus: Path) -> LipJawModel:
    return LipJawModel().fit(open_corpus(corpus).episodes())


@pytest.fixture
def request_() -> LaughRequest:
    labels = ("silence", "fricative", "a", "silence", "fricative", "a", "vowel", "glotstop")
    durations = (0.2, 0.07, 0.13, 0.08, 0.06, 0.15, 0.12, 0.05)
    return LaughRequest(tuple(Phoneme(p, d) for p, d in zip(labels, durations, strict=True)))


@pytest.mark.parametrize("smoother", ["articulatory", "boundary", "mlpg"])
@pytest.mark.parametrize("fps", FRAME_RATES)
def test_every_frame_rate_gives_finite_frames(
    model: LipJawModel, request_: LaughRequest, fps: float, smoother: str
) -> None:
    track = model.predict(request_, fps=fps, smoother=smoother)  # type: ignore[arg-type]
    assert track.n_frames == round(request_.duration * fps)
    assert track.names == LIP_JAW_CHANNELS
    assert track.fps == fps
    assert np.isfinite(track.values).all()


def test_a_request_without_prosody_follows_the_voices_contour(
    model: LipJawModel, request_: LaughRequest
) -> None:
    prosody = natural_prosody(request_.phonemes, intensity=request_.intensity)
    measured = LaughRequest(request_.phonemes, prosody=prosody, intensity=request_.intensity)
    np.testing.assert_array_equal(
        model.predict(request_, fps=25.0).values, model.predict(measured, fps=25.0).values
    )
    # Louder (more intense) laughs open the jaw wider through the contour's energy.
    soft = LaughRequest(request_.phonemes, intensity=0.1)
    jaw = LIP_JAW_CHANNELS.index("open_jaw")
    assert model.predict(request_, fps=25.0).values[:, jaw].max() > (
        model.predict(soft, fps=25.0).values[:, jaw].max()
    )


def test_fitted_model_moves_the_jaw_with_the_calls(model: LipJawModel) -> None:
    request = LaughRequest((Phoneme("silence", 0.3), Phoneme("a", 0.2), Phoneme("silence", 0.3)))
    jaw = model.predict(request, fps=50.0).column("open_jaw")
    assert jaw[15:25].mean() > jaw[:10].mean() + 50  # the jaw opens for /a/ (FAPU)


def test_boundary_cross_fade_removes_jumps(model: LipJawModel, request_: LaughRequest) -> None:
    # A flat contour, so that every jump comes from a change of class.
    n = round(request_.duration * 100)
    flat = LaughRequest(
        request_.phonemes, prosody=Prosody(100.0, np.full(n, 300.0), np.full(n, 0.01))
    )
    hard = LipJawModel(boundary_seconds=0.0)
    for name in ("W_", "mu_"):
        setattr(hard, name, getattr(model, name))
    hard_values = hard.predict(flat, fps=120.0, smoother="boundary").values
    hard_jump = np.abs(np.diff(hard_values, axis=0)).max()
    for smoother in ("boundary", "articulatory"):
        values = model.predict(flat, fps=120.0, smoother=smoother).values  # type: ignore[arg-type]
        assert np.abs(np.diff(values, axis=0)).max() < 0.5 * hard_jump, smoother


def test_mlpg_is_smooth_and_close_to_the_static_means(
    model: LipJawModel, request_: LaughRequest
) -> None:
    for fps in FRAME_RATES:
        static = model.predict(request_, fps=fps, smoother="boundary").values
        trajectory = model.predict(request_, fps=fps, smoother="mlpg").values
        roughness = np.abs(np.diff(trajectory, 2, axis=0)).mean()
        assert roughness < np.abs(np.diff(static, 2, axis=0)).mean()
        spread = static.std(axis=0).mean()
        assert np.sqrt(((trajectory - static) ** 2).mean()) < 0.3 * spread


def test_round_trip_through_arrays(model: LipJawModel, request_: LaughRequest) -> None:
    restored = LipJawModel.from_arrays(model.to_arrays())
    for smoother in ("articulatory", "boundary", "mlpg"):
        np.testing.assert_array_equal(
            restored.predict(request_, fps=30.0, smoother=smoother).values,  # type: ignore[arg-type]
            model.predict(request_, fps=30.0, smoother=smoother).values,  # type: ignore[arg-type]
        )


def test_damaged_arrays_are_refused(model: LipJawModel) -> None:
    arrays = model.to_arrays()
    with pytest.raises(SynthesisError, match="lacks"):
        LipJawModel.from_arrays({k: v for k, v in arrays.items() if k != "W"})
    with pytest.raises(SynthesisError, match="shape"):
        LipJawModel.from_arrays({**arrays, "mu": arrays["mu"][:3]})
    with pytest.raises(SynthesisError, match="non-finite"):
        LipJawModel.from_arrays({**arrays, "W": arrays["W"] * np.nan})
    with pytest.raises(SynthesisError, match="version"):
        LipJawModel.from_arrays({**arrays, "version": np.array(99)})
    with pytest.raises(SynthesisError, match="unknown context"):
        LipJawModel.from_arrays({**arrays, "context": np.array("mood")})


def test_bad_calls_raise(model: LipJawModel, request_: LaughRequest) -> None:
    with pytest.raises(SynthesisError, match="not fitted"):
        LipJawModel().predict(request_, fps=25.0)
    with pytest.raises(SynthesisError, match="fps"):
        model.predict(request_, fps=0.0)
    with pytest.raises(SynthesisError, match="smoother"):
        model.predict(request_, fps=25.0, smoother="spline")  # type: ignore[arg-type]


@pytest.mark.parametrize("fps", [25.0, 100.0, 200.0])
def test_critically_damped_articulators_follow_a_step_without_overshoot(fps: float) -> None:
    step = np.zeros((round(fps), 2))
    half = step.shape[0] // 2
    step[half:] = (100.0, -40.0)
    followed = critically_damped(step, fps, ARTICULATOR_SECONDS)
    assert np.all(np.diff(followed[:, 0]) >= -1e-9)  # monotone: never overshoots or rebounds
    assert followed[:, 0].max() <= 100.0 + 1e-9
    assert followed[:, 0].min() >= -1e-9
    np.testing.assert_allclose(followed[0], (0.0, 0.0), atol=1e-6)  # at rest at both ends
    np.testing.assert_allclose(followed[-1], (100.0, -40.0), atol=1e-6)
    np.testing.assert_allclose(followed[:, 1], -0.4 * followed[:, 0], atol=1e-9)  # linear
    # Zero phase: symmetric about the step's instant, between frames half - 1 and half.
    mirrored = 100.0 - followed[half:][:10, 0]
    np.testing.assert_allclose(followed[half - 1 :: -1][:10, 0], mirrored, atol=1e-6)
    # At 100 fps and above the step spreads over several frames instead of jumping.
    if fps >= 100.0:
        assert np.abs(np.diff(followed[:, 0])).max() < 40.0


def test_the_articulatory_smoother_is_continuous_where_classes_switch(
    model: LipJawModel, request_: LaughRequest
) -> None:
    fps = 200.0
    switching = LipJawModel.from_arrays({**model.to_arrays(), "boundary_seconds": np.array(0.0)})
    unsmoothed = switching.predict(request_, fps=fps, smoother="boundary").values
    jumps = np.abs(np.diff(unsmoothed, axis=0)).max()
    smooth = model.predict(request_, fps=fps, smoother="articulatory").values
    assert np.abs(np.diff(smooth, axis=0)).max() < 0.5 * jumps
