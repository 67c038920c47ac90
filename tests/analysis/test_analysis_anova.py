"""The omnibus tests against R (afex, stats) and pingouin.

R's values come from tests/fixtures/analysis/reference.R, committed as reference.json; the R
call behind each compared number is in the comment beside the comparison.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
import pingouin as pg
import pytest

from analysis import AnalysisError, StudyAnalysis, factorial_anova, friedman, rm_anova
from analysis.anova import greenhouse_geisser, mauchly, orthonormal_contrasts, rm_anova_wide
from analysis.design import ITEMS

TOLERANCE = 1e-6
pytestmark = pytest.mark.filterwarnings("ignore:The inplace keyword:Warning")  # inside pingouin


def long_format(study: StudyAnalysis, item: str) -> pd.DataFrame:
    """One item's complete cases back in long format, conditions as labels."""
    ratings = study.items[item].ratings
    frame = pd.DataFrame(
        ratings.ratings, index=list(ratings.participants), columns=["SS", "SL", "LS", "LL"]
    )
    frame.index.name = "participant"
    return frame.reset_index().melt(
        id_vars="participant", var_name="condition", value_name="rating"
    )


@pytest.mark.parametrize("item", ITEMS)
def test_oneway_anova_matches_r(study: StudyAnalysis, reference: dict[str, Any], item: str) -> None:
    row = study.items[item].anova.iloc[0]
    r = reference[item]["anova"]
    assert study.items[item].n == reference[item]["n"]
    # anova(aov_ez("participant", "rating", d, within = "condition"), correction = "none",
    #       es = "pes"): F, num Df, den Df, Pr(>F), pes
    for ours, theirs in (("F", "F"), ("df1", "df1"), ("df2", "df2"), ("p", "p"), ("np2", "np2")):
        assert row[ours] == pytest.approx(r[theirs], abs=TOLERANCE), ours
    # summary(fit)$pval.adjustments[, c("GG eps", "Pr(>F[GG])")]
    assert row["eps_gg"] == pytest.approx(r["eps_gg"], abs=TOLERANCE)
    assert row["p_gg"] == pytest.approx(r["p_gg"], abs=TOLERANCE)
    # summary(fit)$sphericity.tests[, c("Test statistic", "p-value")]
    assert row["mauchly_W"] == pytest.approx(r["mauchly_W"], abs=TOLERANCE)
    assert row["mauchly_p"] == pytest.approx(r["mauchly_p"], abs=TOLERANCE)
    # anova(fit)$MSE
    assert row["ms_error"] == pytest.approx(r["MSE"], abs=TOLERANCE)


def test_warm_explicit_golden_values(study: StudyAnalysis) -> None:
    row = study.items["warm"].anova.iloc[0]
    # d <- complete cases of item "warm" (P05 dropped: no LS answer)
    # anova(aov_ez("participant", "rating", d, within = "condition"), correction = "none",
    #       es = "pes")  ->  F(3, 66) = 4.83333333333336, p = 0.0042140139884384,
    #                       pes = 0.180124223602485
    assert row["F"] == pytest.approx(4.83333333333336, abs=TOLERANCE)
    assert row["p"] == pytest.approx(0.0042140139884384, abs=TOLERANCE)
    assert row["np2"] == pytest.approx(0.180124223602485, abs=TOLERANCE)
    # summary(aov_ez(...))$pval.adjustments -> GG eps = 0.709345794392523,
    #                                         Pr(>F[GG]) = 0.0109833519618524
    assert row["eps_gg"] == pytest.approx(0.709345794392523, abs=TOLERANCE)
    assert row["p_gg"] == pytest.approx(0.0109833519618524, abs=TOLERANCE)
    # summary(aov_ez(...))$sphericity.tests -> W = 0.557410250547153, p = 0.0334862200061526
    assert row["mauchly_W"] == pytest.approx(0.557410250547153, abs=TOLERANCE)
    assert row["mauchly_p"] == pytest.approx(0.0334862200061526, abs=TOLERANCE)
    assert row["mauchly_p"] < 0.05  # the fixture violates sphericity here


@pytest.mark.parametrize("item", ITEMS)
def test_factorial_anova_matches_r(
    study: StudyAnalysis, reference: dict[str, Any], item: str
) -> None:
    table = study.items[item].factorial
    r = reference[item]["factorial"]
    # anova(aov_ez("participant", "rating", d, within = c("role", "expression")),
    #       correction = "none", es = "pes")
    assert table["source"].tolist() == r["effect"]
    for column in ("F", "df1", "df2", "p", "np2"):
        np.testing.assert_allclose(table[column], r[column], atol=TOLERANCE, rtol=0)


@pytest.mark.parametrize("item", ITEMS)
def test_friedman_matches_r(study: StudyAnalysis, reference: dict[str, Any], item: str) -> None:
    row = study.items[item].friedman.iloc[0]
    r = reference[item]["friedman"]
    # friedman.test(unclass(xtabs(rating ~ participant + condition, d)))
    assert row["chi2"] == pytest.approx(r["chi2"], abs=TOLERANCE)
    assert row["df"] == r["df"]
    assert row["p"] == pytest.approx(r["p"], abs=TOLERANCE)
    assert row["kendall_W"] == pytest.approx(r["chi2"] / (row["n"] * 3), abs=TOLERANCE)


@pytest.mark.parametrize("item", ITEMS)
def test_anova_columns_match_pingouin(study: StudyAnalysis, item: str) -> None:
    data = long_format(study, item)
    ours = rm_anova(data).iloc[0]
    theirs = pg.rm_anova(
        data, dv="rating", within="condition", subject="participant", correction=True, effsize="np2"
    ).iloc[0]
    pairs = {
        "F": "F",
        "df1": "ddof1",
        "df2": "ddof2",
        "p": "p_unc",
        "np2": "np2",
        "eps_gg": "eps",
        "p_gg": "p_GG_corr",
        "mauchly_W": "W_spher",
        "mauchly_p": "p_spher",
    }
    for column, pingouin_column in pairs.items():
        assert ours[column] == pytest.approx(theirs[pingouin_column], abs=TOLERANCE), column
    ours_friedman = friedman(data).iloc[0]
    theirs_friedman = pg.friedman(data, dv="rating", within="condition", subject="participant")
    assert ours_friedman["chi2"] == pytest.approx(theirs_friedman["Q"].iloc[0], abs=TOLERANCE)
    assert ours_friedman["kendall_W"] == pytest.approx(theirs_friedman["W"].iloc[0], abs=1e-9)


@pytest.mark.parametrize("item", ["warm", "cold", "funny"])
def test_factorial_matches_pingouin(study: StudyAnalysis, item: str) -> None:
    data = long_format(study, item)
    data["role"] = data["condition"].str[0]
    data["expression"] = data["condition"].str[1]
    theirs = pg.rm_anova(
        data, dv="rating", within=["role", "expression"], subject="participant", effsize="np2"
    )
    ours = factorial_anova(data)
    np.testing.assert_allclose(ours["F"], theirs["F"], atol=TOLERANCE)
    np.testing.assert_allclose(ours["p"], theirs["p_unc"], atol=TOLERANCE)
    np.testing.assert_allclose(ours["np2"], theirs["np2"], atol=TOLERANCE)


def test_long_format_drops_incomplete_and_ignores_row_order(study: StudyAnalysis) -> None:
    data = long_format(study, "cold")
    shuffled = data.sample(frac=1.0, random_state=np.random.RandomState(7))
    extra = pd.DataFrame({"participant": ["Z9"], "condition": ["SS"], "rating": [5.0]})
    result = rm_anova(pd.concat([shuffled, extra]))
    pd.testing.assert_frame_equal(result, study.items["cold"].anova)


def test_contrasts_are_orthonormal() -> None:
    contrasts = orthonormal_contrasts(4)
    np.testing.assert_allclose(contrasts.T @ contrasts, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(contrasts.sum(axis=0), 0.0, atol=1e-12)


def test_spherical_data_has_epsilon_one(rng: np.random.Generator) -> None:
    # compound symmetry: equal variances and covariances, epsilon exactly 1
    base = rng.normal(size=(200, 1)) + rng.normal(size=(200, 4))
    centred = base - base.mean(axis=0)
    assert 0.9 < greenhouse_geisser(centred) <= 1.0 + 1e-12
    w, p = mauchly(centred)
    assert 0 < w <= 1
    assert 0 <= p <= 1


def test_degenerate_ratings_do_not_crash() -> None:
    constant = np.full((5, 4), 3.0)
    row = rm_anova_wide(constant).iloc[0]
    assert np.isnan(row["F"])
    assert np.isnan(row["mauchly_W"])


@pytest.mark.parametrize("shape", [(1, 4), (5, 3), (5,)])
def test_bad_matrix_shapes(shape: tuple[int, ...]) -> None:
    with pytest.raises(AnalysisError, match="ratings must have shape"):
        rm_anova_wide(np.ones(shape))


def test_unknown_condition_in_long_format() -> None:
    data = pd.DataFrame({"participant": ["a"], "condition": ["XY"], "rating": [1]})
    with pytest.raises(AnalysisError, match="condition='XY'"):
        rm_anova(data)
