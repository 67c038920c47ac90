"""Every post-hoc method against R (emmeans, stats) to 1e-6, and their behaviour.

R's values come from tests/fixtures/analysis/reference.R (reference.json). emmeans and
``combn`` name the pairs "SS - SL" etc. in level order; Table 1's pair (a, b) may be the
reverse, so the sign of differences and t flips then.
"""

from __future__ import annotations

from itertools import combinations
from typing import Any

import numpy as np
import pandas as pd
import pingouin as pg
import pytest
from statsmodels.stats.multicomp import pairwise_tukeyhsd

from analysis import AnalysisError, StudyAnalysis, pairwise_posthoc, pairwise_wilcoxon
from analysis.design import ITEMS, PAIRS
from analysis.posthoc import (
    POSTHOC_COLUMNS,
    pairwise_wilcoxon_wide,
    posthoc_wide,
    stars,
    tukey_p,
)

TOLERANCE = 1e-6


def r_index(contrasts: list[str], a: str, b: str, separator: str = " - ") -> tuple[int, float]:
    """Position of pair (a, b) among R's contrast names, and the sign that maps R's to a − b."""
    if f"{a}{separator}{b}" in contrasts:
        return contrasts.index(f"{a}{separator}{b}"), 1.0
    return contrasts.index(f"{b}{separator}{a}"), -1.0


def assert_like_emmeans(table: pd.DataFrame, r: dict[str, Any]) -> None:
    for row in table.itertuples():
        j, sign = r_index(r["contrast"], row.a, row.b)
        assert row.diff == pytest.approx(sign * r["estimate"][j], abs=TOLERANCE)
        assert row.se == pytest.approx(r["SE"][j], abs=TOLERANCE)
        assert row.df == pytest.approx(r["df"][j], abs=TOLERANCE)
        assert row.statistic == pytest.approx(sign * r["t"][j], abs=TOLERANCE)
        assert row.p_adj == pytest.approx(r["p"][j], abs=TOLERANCE)


@pytest.mark.parametrize("item", ITEMS)
def test_tukey_mv_matches_emmeans_multivariate(
    study: StudyAnalysis, reference: dict[str, Any], item: str
) -> None:
    # pairs(emmeans(fit, ~condition, model = "multivariate"), adjust = "tukey")
    assert_like_emmeans(study.items[item].posthoc["tukey-mv"], reference[item]["tukey_mv"])


@pytest.mark.parametrize("item", ITEMS)
def test_tukey_pooled_matches_emmeans_univariate(
    study: StudyAnalysis, reference: dict[str, Any], item: str
) -> None:
    # pairs(emmeans(fit, ~condition, model = "univariate"), adjust = "tukey"),
    # fit <- aov_ez(..., include_aov = TRUE)
    assert_like_emmeans(study.items[item].posthoc["tukey-pooled"], reference[item]["tukey_pooled"])


@pytest.mark.parametrize("item", ITEMS)
def test_holm_matches_paired_t_tests(
    study: StudyAnalysis, reference: dict[str, Any], item: str
) -> None:
    r = reference[item]["holm"]
    for row in study.items[item].posthoc["holm"].itertuples():
        j, sign = r_index(r["contrast"], row.a, row.b)
        # t.test(x, y, paired = TRUE)$statistic and $p.value
        assert row.statistic == pytest.approx(sign * r["statistic"][j], abs=TOLERANCE)
        assert row.p_unc == pytest.approx(r["p_unc"][j], abs=TOLERANCE)
        # p.adjust(p, method = "holm") over the six pairs
        assert row.p_adj == pytest.approx(r["p_adj"][j], abs=TOLERANCE)


@pytest.mark.parametrize("item", ITEMS)
def test_tukey_independent_matches_tukeyhsd(
    study: StudyAnalysis, reference: dict[str, Any], item: str
) -> None:
    r = reference[item]["tukey_independent"]
    for row in study.items[item].posthoc["tukey-independent"].itertuples():
        j, sign = r_index(r["contrast"], row.a, row.b, separator="-")
        # TukeyHSD(aov(rating ~ condition, data = d))$condition[, c("diff", "p adj")]
        assert row.diff == pytest.approx(sign * r["diff"][j], abs=TOLERANCE)
        assert row.p_adj == pytest.approx(r["p_adj"][j], abs=TOLERANCE)


@pytest.mark.parametrize("item", ["warm", "cold", "spontaneous"])
def test_tukey_independent_matches_statsmodels(study: StudyAnalysis, item: str) -> None:
    ratings = study.items[item].ratings.ratings
    result = pairwise_tukeyhsd(ratings.T.ravel(), np.repeat(["SS", "SL", "LS", "LL"], len(ratings)))
    # statsmodels: pairs (i, j) of its sorted group labels, meandiff = mean(j) − mean(i)
    theirs = {
        (str(g1), str(g2)): (diff, p)
        for (g1, g2), diff, p in zip(
            combinations(result.groupsunique, 2), result.meandiffs, result.pvalues, strict=True
        )
    }
    for row in study.items[item].posthoc["tukey-independent"].itertuples():
        if (row.b, row.a) in theirs:
            diff, p = theirs[(row.b, row.a)]
        else:
            diff, p = theirs[(row.a, row.b)]
            diff = -diff
        assert row.diff == pytest.approx(diff, abs=1e-12)
        assert row.p_adj == pytest.approx(p, abs=1e-9)


@pytest.mark.parametrize("item", ITEMS)
def test_wilcoxon_matches_r(study: StudyAnalysis, reference: dict[str, Any], item: str) -> None:
    r = reference[item]["wilcoxon"]
    for row in study.items[item].wilcoxon.itertuples():
        j, sign = r_index(r["contrast"], row.a, row.b)
        # wilcox.test(x, y, paired = TRUE)$p.value, then p.adjust(p, method = "holm")
        assert row.p_unc == pytest.approx(r["p_unc"][j], abs=TOLERANCE)
        assert row.p_adj == pytest.approx(r["p_adj"][j], abs=TOLERANCE)
        if sign > 0:  # R's V is the positive-rank sum of x − y, x the first level
            assert row.statistic == pytest.approx(r["statistic"][j], abs=TOLERANCE)


def test_warm_shows_why_the_default_is_multivariate(study: StudyAnalysis) -> None:
    # warm violates sphericity (Mauchly p = .033): the pooled error term finds SL > LS,
    # each pair's own error term does not.
    # pairs(emmeans(fit, ~condition, model = "univariate"), adjust = "tukey"): SL - LS
    #     p = 0.024180615106673
    # pairs(emmeans(fit, ~condition, model = "multivariate"), adjust = "tukey"): SL - LS
    #     p = 0.0985442566443986
    warm = study.items["warm"].posthoc
    pooled = warm["tukey-pooled"].set_index(["a", "b"]).loc[("SL", "LS")]
    own = warm["tukey-mv"].set_index(["a", "b"]).loc[("SL", "LS")]
    assert pooled["p_adj"] == pytest.approx(0.024180615106673, abs=TOLERANCE)
    assert own["p_adj"] == pytest.approx(0.0985442566443986, abs=TOLERANCE)


@pytest.mark.filterwarnings("ignore:The inplace keyword:Warning")
def test_holm_matches_pingouin(study: StudyAnalysis) -> None:
    ratings = study.items["cold"].ratings
    frame = pd.DataFrame(
        ratings.ratings, index=list(ratings.participants), columns=["SS", "SL", "LS", "LL"]
    ).rename_axis("participant")
    data = frame.reset_index().melt(
        id_vars="participant", var_name="condition", value_name="rating"
    )
    theirs = pg.pairwise_tests(
        data, dv="rating", within="condition", subject="participant", padjust="holm"
    )
    ours = pairwise_posthoc(data, method="holm")
    for row in ours.itertuples():
        match = theirs[
            ((theirs["A"] == row.a) & (theirs["B"] == row.b))
            | ((theirs["A"] == row.b) & (theirs["B"] == row.a))
        ].iloc[0]
        assert abs(row.statistic) == pytest.approx(abs(match["T"]), abs=TOLERANCE)
        assert row.p_adj == pytest.approx(match["p_corr"], abs=TOLERANCE)


def test_tables_have_fixed_columns_and_paper_order(study: StudyAnalysis) -> None:
    result = study.items["boring"]
    for table in [*result.posthoc.values(), result.wilcoxon]:
        assert tuple(table.columns) == POSTHOC_COLUMNS
        assert list(zip(table["a"], table["b"], strict=True)) == list(PAIRS)
        assert (table["p_adj"] >= table["p_unc"] - 1e-12).all()
        means = result.means
        np.testing.assert_allclose(table["diff"], [means[a] - means[b] for a, b in PAIRS])


def test_pairs_by_participant_not_row_order(rng: np.random.Generator) -> None:
    ratings = rng.integers(1, 6, size=(12, 4)).astype(float)
    frame = pd.DataFrame(ratings, columns=["SS", "SL", "LS", "LL"])
    frame["participant"] = [f"p{i}" for i in range(12)]
    data = frame.melt(id_vars="participant", var_name="condition", value_name="rating")
    shuffled = data.sample(frac=1.0, random_state=np.random.RandomState(3))
    for method in ("tukey-mv", "holm"):
        pd.testing.assert_frame_equal(
            pairwise_posthoc(shuffled, method=method), posthoc_wide(ratings, method)
        )
    pd.testing.assert_frame_equal(pairwise_wilcoxon(shuffled), pairwise_wilcoxon(data))


def test_zero_differences_are_handled() -> None:
    ratings = np.array([[3, 3, 2, 4], [4, 4, 3, 5], [2, 2, 2, 3], [5, 5, 4, 5], [3, 3, 1, 4.0]])
    wilcoxon = pairwise_wilcoxon_wide(ratings)
    sl_ss = wilcoxon.iloc[0]  # SL − SS: every difference is zero
    assert sl_ss["p_unc"] == 1.0
    assert sl_ss["higher"] == ""
    assert sl_ss["stars"] == ""
    mv = posthoc_wide(ratings, "tukey-mv").iloc[0]
    assert mv["p_adj"] == 1.0
    assert mv["statistic"] == 0.0


def test_tukey_p_is_monotone_and_bounded() -> None:
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 6.0])
    p = tukey_p(t, 23.0)
    assert p[0] == 1.0
    assert np.all(np.diff(p) < 0)
    assert np.all((p >= 0) & (p <= 1))
    np.testing.assert_allclose(tukey_p(-t, 23.0), p)
    assert tukey_p(np.array([np.inf]), 10.0)[0] == 0.0


@pytest.mark.parametrize(
    ("p", "expected"),
    [
        (0.0001, "***"),
        (0.001, "**"),
        (0.0099, "**"),
        (0.01, "*"),
        (0.049, "*"),
        (0.05, ""),
        (0.7, ""),
        (float("nan"), ""),
    ],
)
def test_stars(p: float, expected: str) -> None:
    assert stars(p) == expected


def test_unknown_method() -> None:
    with pytest.raises(AnalysisError, match="posthoc method 'scheffe' is not one of tukey-mv"):
        posthoc_wide(np.ones((5, 4)), "scheffe")  # type: ignore[arg-type]
