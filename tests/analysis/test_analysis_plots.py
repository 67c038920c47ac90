"""Cousineau–Morey intervals and the figures."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from analysis import (
    AnalysisError,
    StudyAnalysis,
    plot_condition_means,
    plot_interactions,
    within_subject_ci,
)
from analysis.plots import figure_png

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_within_subject_ci_by_hand() -> None:
    ratings = np.array([[1.0, 2, 3, 4], [2, 3, 3, 5], [1, 1, 2, 4], [3, 4, 5, 5], [2, 2, 4, 4]])
    means, half = within_subject_ci(ratings)
    n, k = ratings.shape
    normalised = ratings - ratings.mean(axis=1)[:, None] + ratings.mean()
    expected = (
        stats.t.ppf(0.975, n - 1)
        * np.sqrt(normalised.var(axis=0, ddof=1) * k / (k - 1))
        / np.sqrt(n)
    )
    np.testing.assert_allclose(means, ratings.mean(axis=0))
    np.testing.assert_allclose(half, expected)


def test_between_subject_offsets_do_not_widen_the_interval(rng: np.random.Generator) -> None:
    ratings = rng.normal(size=(30, 4))
    shifted = ratings + rng.normal(0, 10, size=(30, 1))  # large participant offsets
    np.testing.assert_allclose(within_subject_ci(ratings)[1], within_subject_ci(shifted)[1])


@pytest.mark.parametrize(("shape", "confidence"), [((1, 4), 0.95), ((5, 4), 1.5)])
def test_bad_arguments(shape: tuple[int, int], confidence: float) -> None:
    with pytest.raises(AnalysisError):
        within_subject_ci(np.ones(shape), confidence=confidence)


def test_figures_render_every_item(study: StudyAnalysis) -> None:
    items = {item: result.ratings for item, result in study.items.items()}
    means = plot_condition_means(items)
    assert len([axes for axes in means.axes if axes.get_visible()]) == 9
    assert figure_png(means).startswith(PNG_MAGIC)
    interactions = plot_interactions(items, order=["warm", "cold"])
    assert len([axes for axes in interactions.axes if axes.get_visible()]) == 2
    assert interactions.axes[0].get_title().startswith("Warm")


def test_unknown_item_in_order(study: StudyAnalysis) -> None:
    items = {"warm": study.items["warm"].ratings}
    with pytest.raises(AnalysisError, match="no ratings for item"):
        plot_condition_means(items, order=["cold"])
