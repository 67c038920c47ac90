"""The batch path of the power simulation equals the real analysis, study by study, to 1e-9.

:mod:`analysis.batch` recomputes the RM-ANOVA and the post-hoc tests of many simulated studies
at once; these tests run the per-study functions behind Table 1 (``analysis.rm_anova`` and
``analysis.pairwise_posthoc``, long format in) on the same studies and compare every number.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from analysis import AnalysisError, pairwise_posthoc, rm_anova
from analysis.batch import (
    batch_holm,
    batch_posthoc,
    batch_rm_anova,
    posthoc_df,
    tukey_survival,
)
from analysis.design import CONDITIONS, POSTHOC_METHODS
from analysis.power_model import moments_model

TOLERANCE = 1e-9


def long_format(ratings: np.ndarray) -> pd.DataFrame:
    """One simulated study (n × 4) as the tidy rows the real analysis reads."""
    n = ratings.shape[0]
    return pd.DataFrame(
        {
            "participant": np.repeat([f"P{i:03d}" for i in range(n)], len(CONDITIONS)),
            "condition": np.tile(CONDITIONS, n),
            "rating": ratings.ravel(),
        }
    )


def studies(rng: np.random.Generator) -> list[np.ndarray]:
    """Stacks of simulated studies of several sizes, plus degenerate ones."""
    model = moments_model(
        "warm",
        {"SS": 2.8, "SL": 3.3, "LS": 2.2, "LL": 3.6},
        {"SS": 1.0, "SL": 0.9, "LS": 1.1, "LL": 0.8},
        0.4,
    )
    stacks = [model.simulate(n, 3, rng) for n in (4, 8, 48)]
    constant = np.full((1, 6, 4), 3)
    same_difference = np.array([[[3, 4, 2, 2], [2, 3, 2, 3], [4, 5, 1, 3], [1, 2, 5, 1]]])
    return [*stacks, constant, same_difference]


def assert_close(ours: object, theirs: object, where: str) -> None:
    a, b = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
    assert np.array_equal(np.isnan(a), np.isnan(b)), where
    assert np.array_equal(np.isinf(a), np.isinf(b)), where
    finite = np.isfinite(b)
    scale = np.maximum(1.0, np.abs(b[finite]))
    assert np.all(np.abs(a[finite] - b[finite]) <= TOLERANCE * scale), where


def test_rm_anova_equals_the_real_analysis(rng: np.random.Generator) -> None:
    for stack in studies(rng):
        batch = batch_rm_anova(stack)
        for index, ratings in enumerate(stack):
            real = rm_anova(long_format(ratings)).iloc[0]
            where = f"n={stack.shape[1]} study {index}"
            assert batch.df1 == real["df1"]
            assert batch.df2 == real["df2"]
            for column in ("F", "p", "np2", "eps_gg", "p_gg", "ms_error"):
                assert_close(getattr(batch, column)[index], real[column], f"{where} {column}")


@pytest.mark.parametrize("method", POSTHOC_METHODS)
def test_posthoc_equals_the_real_analysis(rng: np.random.Generator, method: str) -> None:
    for stack in studies(rng):
        batch = batch_posthoc(stack, method)  # type: ignore[arg-type]
        for index, ratings in enumerate(stack):
            real = pairwise_posthoc(long_format(ratings), method=method)  # type: ignore[arg-type]
            where = f"{method} n={stack.shape[1]} study {index}"
            assert np.all(real["df"] == batch.df)
            for ours, column in (("diff", "diff"), ("se", "se"), ("t", "statistic")):
                assert_close(getattr(batch, ours)[index], real[column], f"{where} {column}")
            assert_close(batch.p_unc[index], real["p_unc"], f"{where} p_unc")
            assert_close(batch.p_adj[index], real["p_adj"], f"{where} p_adj")
            stars = (batch.p_adj[index] < 0.05).tolist()
            assert stars == (real["stars"] != "").tolist(), where


def test_degenerate_studies_behave_like_the_real_analysis() -> None:
    constant = batch_rm_anova(np.full((1, 6, 4), 3.0))
    assert np.isnan(constant.F[0])
    assert constant.eps_gg[0] == 1.0
    same = batch_posthoc(np.array([[[3, 4, 2, 2], [2, 3, 2, 3], [4, 5, 1, 3], [1, 2, 5, 1]]]))
    assert same.se[0, 0] == 0.0  # every participant: SL − SS = 1
    assert np.isinf(same.t[0, 0])
    assert same.p_adj[0, 0] == 0.0


@pytest.mark.parametrize("df", [3.0, 7.0, 47.0, 141.0, 1000.0])
def test_tukey_interpolant_equals_scipy(df: float) -> None:
    q = np.concatenate([np.linspace(0.05, 8.0, 12), [12.0, 25.0, 60.0]])
    exact = stats.studentized_range.sf(q, 4, df)
    assert np.max(np.abs(tukey_survival(df)(q / np.sqrt(2.0)) - exact)) < 1e-10
    assert tukey_survival(df)(np.array([0.0, np.inf, np.nan])).tolist()[:2] == [1.0, 0.0]


def test_holm_equals_statsmodels(rng: np.random.Generator) -> None:
    from statsmodels.stats.multitest import multipletests

    p = rng.uniform(0, 0.2, size=(8, 6))
    p[0, :2] = 0.01  # a tie
    expected = np.array([multipletests(row, method="holm")[1] for row in p])
    assert np.allclose(batch_holm(p), expected, rtol=0, atol=1e-15)


def test_posthoc_df_and_bad_input() -> None:
    assert [posthoc_df(m, 16) for m in POSTHOC_METHODS] == [15.0, 45.0, 15.0, 60.0]
    with pytest.raises(AnalysisError, match="shape"):
        batch_rm_anova(np.ones((3, 4)))
    with pytest.raises(AnalysisError, match="not one of"):
        batch_posthoc(np.ones((1, 4, 4)), "scheffe")  # type: ignore[arg-type]
    with pytest.raises(AnalysisError, match="need k=4, df=15"):
        batch_posthoc(np.ones((1, 16, 4)), tukey=tukey_survival(7.0))
