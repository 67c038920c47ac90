"""The lip/jaw CGM's numerics: context features, sufficient statistics, eq. 3 fit and back-off."""

from __future__ import annotations

import numpy as np
import pytest

from synthesis import Prosody, SynthesisError
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.lipjaw import CONTEXT_KINDS, CGMStatistics, context_features, fit_cgm, mlpg
from synthesis.lipjaw.context import ENERGY_FLOOR, ENERGY_TOP, context_size
from synthesis.lipjaw.statistics import velocities
from synthesis.phonemes import PHONEMES

D = len(LIP_JAW_CHANNELS)


def _episode(rng: np.random.Generator, n: int, classes: list[int]) -> tuple[np.ndarray, ...]:
    """Random frames from known per-class linear models, plus noise."""
    theta = rng.normal(size=(n, 3))
    labels = rng.choice(classes, size=n)
    W = np.stack([np.full((D, 3), k + 1.0) + np.arange(D)[:, None] for k in range(len(PHONEMES))])
    mu = np.arange(len(PHONEMES))[:, None] * 10.0 + np.zeros(D)
    x = np.einsum("tdc,tc->td", W[labels], theta) + mu[labels] + rng.normal(size=(n, D))
    return x, theta, labels


def _stats(rng: np.random.Generator, episodes: int = 4, classes: list[int] | None = None):
    stats = CGMStatistics(D, 3)
    data = []
    for _ in range(episodes):
        x, theta, labels = _episode(rng, 200, classes or list(range(13)))
        stats.add(x, theta, labels, fps=25.0)
        data.append((x, theta, labels))
    return stats, data


def test_fit_equals_least_squares(rng: np.random.Generator) -> None:
    stats, data = _stats(rng)
    model = fit_cgm(stats, ridge=0.0, prior_frames=0.0)
    x = np.vstack([d[0] for d in data])
    dx = np.vstack([velocities(d[0], 25.0) for d in data])
    theta = np.vstack([d[1] for d in data])
    labels = np.concatenate([d[2] for d in data])
    for k in range(13):
        rows = labels == k
        omega = np.hstack([theta[rows], np.ones((rows.sum(), 1))])
        Z = np.linalg.lstsq(omega, x[rows], rcond=None)[0].T
        np.testing.assert_allclose(model.W_[k], Z[:, :3], atol=1e-8)
        np.testing.assert_allclose(model.mu_[k], Z[:, 3], atol=1e-8)
        residual = x[rows] - omega @ Z.T
        np.testing.assert_allclose(model.sigma_[k], residual.T @ residual / rows.sum(), atol=1e-5)
        Z_delta = np.linalg.lstsq(omega, dx[rows], rcond=None)[0].T
        np.testing.assert_allclose(model.delta_mu_[k], Z_delta[:, 3], atol=1e-8)
    assert model.counts_[:13].sum() == x.shape[0]
    assert model.counts_[13] == 0


def test_statistics_of_two_halves_merge_into_the_whole(rng: np.random.Generator) -> None:
    whole = CGMStatistics(D, 3)
    first, second = CGMStatistics(D, 3), CGMStatistics(D, 3)
    for i in range(6):
        x, theta, labels = _episode(rng, 120, [0, 5, 11])
        whole.add(x, theta, labels, fps=25.0)
        (first if i % 2 else second).add(x, theta, labels, fps=25.0)
    merged = first.merge(second)
    for key, value in whole.to_arrays().items():
        np.testing.assert_allclose(merged.to_arrays()[key], value, rtol=1e-12, atol=1e-9)
    restored = CGMStatistics.from_arrays(merged.to_arrays())
    np.testing.assert_array_equal(restored.y_y, merged.y_y)


def test_statistics_accept_labels_and_reject_bad_input(rng: np.random.Generator) -> None:
    x, theta, labels = _episode(rng, 50, [0, 11])
    by_index = CGMStatistics(D, 3).add(x, theta, labels, fps=25.0)
    by_label = CGMStatistics(D, 3).add(x, theta, [PHONEMES[k] for k in labels], fps=25.0)
    np.testing.assert_array_equal(by_index.y_omega, by_label.y_omega)
    stats = CGMStatistics(D, 3)
    with pytest.raises(SynthesisError, match="shape"):
        stats.add(x[:, :5], theta, labels, fps=25.0)
    with pytest.raises(SynthesisError, match="match"):
        stats.add(x, theta[:10], labels, fps=25.0)
    with pytest.raises(SynthesisError, match="unknown pseudo-phoneme"):
        stats.add(x, theta, ["a"] * 49 + ["la"], fps=25.0)
    with pytest.raises(SynthesisError, match="finite"):
        stats.add(np.full_like(x, np.nan), theta, labels, fps=25.0)
    with pytest.raises(SynthesisError, match="cannot merge"):
        stats.merge(CGMStatistics(D, 2))
    with pytest.raises(SynthesisError, match="shape"):
        CGMStatistics.from_arrays({**stats.to_arrays(), "counts": np.zeros(3)})


def test_phoneme_without_frames_backs_off_to_its_voicing_group(rng: np.random.Generator) -> None:
    voiced = [PHONEMES.index(p) for p in ("nasal", "e", "a")]
    stats, _ = _stats(rng, classes=[0, 5, *voiced])
    model = fit_cgm(stats, prior_frames=5.0)
    vowel = PHONEMES.index("vowel")
    assert model.counts_[vowel] == 0
    assert model.prior_weight_[vowel] == 1.0
    np.testing.assert_allclose(model.W_[vowel], model.pooled_[0][:, :3])
    # The voiced pooled model is the frame-weighted mean of the voiced classes' fits.
    counts = model.counts_[voiced]
    expected = (counts[:, None, None] * model.W_[voiced]).sum(0) / counts.sum()
    np.testing.assert_allclose(model.W_[vowel], expected, rtol=0.05)
    for array in (model.W_, model.mu_, model.sigma_, model.delta_sigma_):
        assert np.isfinite(array).all()
    assert (np.linalg.eigvalsh(model.sigma_) > 0).all()


def test_shrinkage_weighs_a_class_by_its_count(rng: np.random.Generator) -> None:
    stats, _ = _stats(rng, episodes=1)
    model = fit_cgm(stats, prior_frames=20.0)
    n = model.counts_
    np.testing.assert_allclose(model.prior_weight_[n > 0], 20.0 / (n[n > 0] + 20.0))
    own = fit_cgm(stats, prior_frames=0.0)
    pooled = fit_cgm(stats, prior_frames=1e12)
    unvoiced = [k for k, p in enumerate(PHONEMES) if n[k] > 0 and p in ("silence", "ne", "click")]
    np.testing.assert_allclose(pooled.W_[unvoiced], pooled.pooled_[1][None, :, :3].repeat(3, 0))
    # A class's fit lies between its own MLE and its pooled model.
    for k in unvoiced:
        gap_own = np.abs(model.mu_[k] - own.mu_[k])
        assert (gap_own <= np.abs(pooled.mu_[k] - own.mu_[k]) + 1e-9).all()


def test_fit_rejects_bad_options(rng: np.random.Generator) -> None:
    stats, _ = _stats(rng, episodes=1)
    with pytest.raises(SynthesisError, match="ridge"):
        fit_cgm(stats, ridge=-1.0)
    with pytest.raises(SynthesisError, match="prior_frames"):
        fit_cgm(stats, prior_frames=float("nan"))
    with pytest.raises(SynthesisError, match="context"):
        fit_cgm(stats, context="energy")
    with pytest.raises(SynthesisError, match="empty"):
        fit_cgm(CGMStatistics(D, 3))


def test_context_features_columns_and_values() -> None:
    pitch = np.array([0, 0, 300, 600, 0, 0], dtype=float)
    energy = np.array([ENERGY_FLOOR, 1e-3, ENERGY_TOP, ENERGY_TOP, 1e-6, 0.0])
    prosody = Prosody(100.0, pitch, energy)
    times = np.arange(6) / 100.0
    theta = context_features(prosody, times)
    np.testing.assert_allclose(theta[:, 0], [0, np.log(10) / np.log(500), 1, 1, 0, 0])
    np.testing.assert_allclose(theta[:, 1], [0, 0, 1, 1, 0, 0])
    np.testing.assert_allclose(theta[:, 2], [0, 0, 0, 1, 1, 1])  # held at the ends
    np.testing.assert_allclose(context_features(prosody, np.array([0.015]))[0, 1], 0.5)
    for kind in CONTEXT_KINDS:
        assert context_features(prosody, times, kind=kind).shape == (6, context_size(kind))
    bins = context_features(prosody, times, kind="energy_bins")
    np.testing.assert_array_equal(bins, [[0, 0], [1, 0], [1, 1], [1, 1], [0, 0], [0, 0]])
    with pytest.raises(SynthesisError, match="unknown context"):
        context_features(prosody, times, kind="loudness")  # type: ignore[arg-type]
    with pytest.raises(SynthesisError, match="one-dimensional"):
        context_features(prosody, times[:, None])


def test_unvoiced_prosody_has_zero_log_pitch() -> None:
    prosody = Prosody(100.0, np.zeros(10), np.full(10, 1e-3))
    assert (context_features(prosody, np.linspace(0, 0.1, 7))[:, 2] == 0).all()


def test_mlpg_equals_the_dense_solution(rng: np.random.Generator) -> None:
    n, d, fps = 9, 4, 60.0
    mean, delta = rng.normal(size=(n, d)), rng.normal(size=(n, d)) * 10
    precision, delta_precision = rng.uniform(0.5, 2, (n, d)), rng.uniform(1e-3, 1e-2, (n, d))
    out = mlpg(mean, precision, delta, delta_precision, fps=fps)
    window = np.gradient(np.eye(n), 1.0 / fps, axis=0)  # the velocities of the statistics
    np.testing.assert_allclose(window @ mean, velocities(mean, fps))
    for c in range(d):
        lhs = np.diag(precision[:, c]) + window.T @ np.diag(delta_precision[:, c]) @ window
        rhs = precision[:, c] * mean[:, c] + window.T @ (delta_precision[:, c] * delta[:, c])
        np.testing.assert_allclose(out[:, c], np.linalg.solve(lhs, rhs), atol=1e-10)
