"""The mixed models against R: lme4 + lmerTest for the LMM, ordinal::clmm for the CLMM.

R's values come from tests/fixtures/analysis/mixed_reference.R, run on three studies and
committed as JSON: mixed_fixed.csv and mixed_rotate.csv (made by make_mixed_studies.py, with
riddle effects) and the ANOVA fixture study.csv (riddles without effects: singular fits). The R
call behind each compared number is in the comment beside the comparison.

The tolerances are those the two optimisers' convergence allows: ours reach the optimum to
~1e-10; lme4's bobyqa stops ~1e-5 from it in θ (which moves Satterthwaite's df by up to ~4e-5
relative) and clmm's nlminb ~2e-5 in its estimates.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from analysis import AnalysisError, StudyAnalysis, analyze, clmm, lmm, mixed_models, read_responses
from analysis.design import PAIRS
from analysis.laplace import LaplaceLikelihood, ordinal_data
from analysis.mixed import crossed_system, mixed_design
from analysis.mixed_fit import disagreements
from analysis.ordinal_mixed import _start

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "analysis"
STUDIES = {"mixed_fixed": "mixed_fixed.json", "mixed_rotate": "mixed_rotate.json"}
STUDIES["study"] = "study_mixed.json"
LMM_TOLERANCE = {"estimate": 1e-6, "se": 1e-5, "t": 1e-4, "p": 1e-5}
LMM_DF_RELATIVE = 1e-4
CLMM_TOLERANCE = {"estimate": 1e-4, "se": 2e-5, "z": 1e-4, "p": 1e-4}
VARIANCE_TOLERANCE = {"lmm": 2e-5, "clmm": 1e-4}
LOGLIK_TOLERANCE = 1e-7


@pytest.fixture(scope="module")
def fitted() -> dict[str, tuple[StudyAnalysis, dict[str, Any]]]:
    """Each study analysed with the mixed models, and R's values for it."""
    result = {}
    for study, golden in STUDIES.items():
        responses = read_responses(FIXTURES / f"{study}.csv")
        reference = json.loads((FIXTURES / golden).read_text(encoding="utf-8"))["items"]
        result[study] = (analyze(responses, mixed=True), reference)
    return result


def cases() -> list[tuple[str, str]]:
    items = ("funny", "understood", "agent_liking", "spontaneous", "warm", "amusing", "stiff")
    return [(study, item) for study in STUDIES for item in (*items, "boring", "cold")]


@pytest.mark.parametrize(("study", "item"), cases())
def test_lmm_matches_lmer(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]], study: str, item: str
) -> None:
    analysis, reference = fitted[study]
    fit = analysis.items[item].mixed.lmm  # type: ignore[union-attr]
    r = reference[item]["lmm"]
    assert fit.n_obs == reference[item]["n_obs"]
    # summary(lmerTest::lmer(rating ~ condition + (1 | participant) + (1 | riddle)))$coefficients:
    # Estimate, Std. Error, df (Satterthwaite), t value, Pr(>|t|)
    for row in fit.fixed.itertuples():
        theirs = r["fixed"][row.term]
        for key, tolerance in LMM_TOLERANCE.items():
            assert getattr(row, key) == pytest.approx(theirs[key], abs=tolerance), (row.term, key)
        assert row.df == pytest.approx(theirs["df"], rel=LMM_DF_RELATIVE), row.term
    # as.data.frame(VarCorr(fit))$vcov
    for group in ("participant", "riddle", "residual"):
        ours = getattr(fit.variances, group)
        assert ours == pytest.approx(r["variances"][group], abs=VARIANCE_TOLERANCE["lmm"]), group
    # logLik(fit) (REML) and isSingular(fit)
    assert fit.reml_loglik == pytest.approx(r["reml_loglik"], abs=LOGLIK_TOLERANCE)
    assert fit.singular == r["singular"]
    # contest(fit, L, joint = FALSE) for the pairs a - b, p.adjust(p, "holm")
    contrasts = r["contrasts"]
    assert list(zip(fit.contrasts["a"], fit.contrasts["b"], strict=True)) == list(PAIRS)
    np.testing.assert_allclose(fit.contrasts["estimate"], contrasts["estimate"], atol=1e-6)
    np.testing.assert_allclose(fit.contrasts["se"], contrasts["se"], atol=1e-5)
    np.testing.assert_allclose(fit.contrasts["df"], contrasts["df"], rtol=LMM_DF_RELATIVE)
    np.testing.assert_allclose(fit.contrasts["statistic"], contrasts["t"], atol=1e-4)
    np.testing.assert_allclose(fit.contrasts["p"], contrasts["p"], atol=1e-5)
    np.testing.assert_allclose(fit.contrasts["p_adj"], contrasts["p_holm"], atol=1e-5)


@pytest.mark.parametrize(("study", "item"), cases())
def test_clmm_matches_ordinal(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]], study: str, item: str
) -> None:
    analysis, reference = fitted[study]
    fit = analysis.items[item].mixed.clmm  # type: ignore[union-attr]
    r = reference[item]["clmm"]
    # cfit <- ordinal::clmm(ordered(rating) ~ condition + (1 | participant) + (1 | riddle))
    # cfit$alpha and summary(cfit)$coefficients[thresholds, "Std. Error"]
    assert list(fit.thresholds["threshold"]) == list(r["thresholds"])
    np.testing.assert_allclose(
        fit.thresholds["estimate"], list(r["thresholds"].values()), atol=1e-4
    )
    np.testing.assert_allclose(fit.thresholds["se"], list(r["threshold_se"].values()), atol=2e-5)
    # summary(cfit)$coefficients[terms, ]: Estimate, Std. Error, z value, Pr(>|z|)
    for row in fit.fixed.itertuples():
        theirs = r["fixed"][row.term]
        for key, tolerance in CLMM_TOLERANCE.items():
            assert getattr(row, key) == pytest.approx(theirs[key], abs=tolerance), (row.term, key)
    # cfit$ST^2, the variances of the random effects (VarCorr(cfit))
    for group in ("participant", "riddle"):
        ours = getattr(fit.variances, group)
        assert ours == pytest.approx(r["variances"][group], abs=VARIANCE_TOLERANCE["clmm"]), group
    # logLik(cfit)
    assert fit.loglik == pytest.approx(r["loglik"], abs=LOGLIK_TOLERANCE)
    assert fit.hessian == "clmm"
    # clmm's boundary: a standard deviation below 1e-3 (paratBoundary2)
    assert fit.singular == (min(r["variances"].values()) < 1e-6)
    # L %*% beta, sqrt(diag(L %*% vcov(cfit) %*% t(L))), 2 * pnorm(-|z|), p.adjust(, "holm")
    contrasts = r["contrasts"]
    np.testing.assert_allclose(fit.contrasts["estimate"], contrasts["estimate"], atol=1e-4)
    np.testing.assert_allclose(fit.contrasts["se"], contrasts["se"], atol=2e-5)
    np.testing.assert_allclose(fit.contrasts["statistic"], contrasts["z"], atol=1e-4)
    np.testing.assert_allclose(fit.contrasts["p"], contrasts["p"], atol=1e-4)
    np.testing.assert_allclose(fit.contrasts["p_adj"], contrasts["p_holm"], atol=1e-4)
    assert fit.contrasts["df"].isna().all()


def test_warm_explicit_golden_values(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]],
) -> None:
    models = fitted["mixed_fixed"][0].items["warm"].mixed
    assert models is not None
    lmm_row = models.lmm.fixed.set_index("term").loc["conditionLS"]
    # d <- mixed_fixed.csv, item "warm" (95 answers: P04 skipped LS)
    # summary(lmer(rating ~ condition + (1 | participant) + (1 | riddle), d))$coefficients
    #   conditionLS: Estimate -0.340426231642472, Std. Error 0.197799870651544,
    #   df 65.278211983038, t value -1.72106397502244, Pr(>|t|) 0.0899759532108631
    assert lmm_row["estimate"] == pytest.approx(-0.340426231642472, abs=1e-6)
    assert lmm_row["se"] == pytest.approx(0.197799870651544, abs=1e-6)
    assert lmm_row["df"] == pytest.approx(65.278211983038, rel=1e-4)
    assert lmm_row["p"] == pytest.approx(0.0899759532108631, abs=1e-5)
    # as.data.frame(VarCorr(fit))$vcov: participant 0.439982738299419,
    #   riddle 0.157616963105454, residual 0.456645341698432
    assert models.lmm.variances.participant == pytest.approx(0.439982738299419, abs=2e-5)
    assert models.lmm.variances.riddle == pytest.approx(0.157616963105454, abs=2e-5)
    assert models.lmm.variances.residual == pytest.approx(0.456645341698432, abs=2e-5)
    clmm_row = models.clmm.fixed.set_index("term").loc["conditionLS"]
    # summary(clmm(ordered(rating) ~ condition + (1 | participant) + (1 | riddle), d)):
    #   conditionLS: Estimate -1.03857535927455, Std. Error 0.597426291420795,
    #   z value -1.73841589194981, Pr(>|z|) 0.0821375584665987
    assert clmm_row["estimate"] == pytest.approx(-1.03857535927455, abs=1e-4)
    assert clmm_row["se"] == pytest.approx(0.597426291420795, abs=2e-5)
    assert clmm_row["p"] == pytest.approx(0.0821375584665987, abs=1e-4)
    # cfit$ST$participant^2 = 3.71363775036626, cfit$ST$riddle^2 = 1.18057461357466,
    # logLik(cfit) = -116.159229635381
    assert models.clmm.variances.participant == pytest.approx(3.71363775036626, abs=1e-4)
    assert models.clmm.variances.riddle == pytest.approx(1.18057461357466, abs=1e-4)
    assert models.clmm.loglik == pytest.approx(-116.159229635381, abs=1e-7)


def test_singular_fits_are_flagged_not_hidden(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]],
) -> None:
    # isSingular(lmer(...)) is TRUE for mixed_rotate's spontaneous and study.csv's warm,
    # stiff and boring: the riddle variance is at 0
    singular = {
        (study, item)
        for study, (analysis, _) in fitted.items()
        for item, models in analysis.mixed.items()
        if models.lmm.singular
    }
    assert singular == {
        ("mixed_rotate", "spontaneous"),
        ("study", "warm"),
        ("study", "stiff"),
        ("study", "boring"),
    }
    fit = fitted["mixed_rotate"][0].items["spontaneous"].mixed.lmm  # type: ignore[union-attr]
    assert fit.variances.riddle == 0.0
    assert fit.theta[1] == 0.0
    assert np.isfinite(fit.fixed["df"]).all()  # Satterthwaite still defined at the boundary


def test_long_format_functions_equal_the_analysis(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]],
) -> None:
    responses = read_responses(FIXTURES / "mixed_fixed.csv")
    rows = responses[responses["item"] == "cold"].rename(
        columns={"rating": "score", "riddle": "stimulus_id"}
    )
    ours = lmm(rows, dv="score", stimulus="stimulus_id")
    ordinal = clmm(rows, dv="score", stimulus="stimulus_id")
    models = fitted["mixed_fixed"][0].items["cold"].mixed
    assert models is not None
    pd.testing.assert_frame_equal(ours.fixed, models.lmm.fixed, atol=1e-9)
    pd.testing.assert_frame_equal(ordinal.fixed, models.clmm.fixed, atol=1e-6)
    both = mixed_models(rows, dv="score", stimulus="stimulus_id")
    assert both.lmm.reml_loglik == pytest.approx(ours.reml_loglik, abs=1e-9)


def test_missing_answers_stay_in_the_mixed_models(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]],
) -> None:
    # P04 skipped LS of warm: out of the ANOVA (23 complete participants), in the LMM (24)
    result = fitted["mixed_fixed"][0].items["warm"]
    assert result.n == 23
    assert result.mixed is not None
    assert result.mixed.lmm.n_participants == 24
    assert result.mixed.lmm.n_obs == 95


def test_disagreements_compare_significance_and_direction(
    fitted: dict[str, tuple[StudyAnalysis, dict[str, Any]]],
) -> None:
    analysis = fitted["mixed_fixed"][0]
    found = disagreements(analysis.table1, analysis.mixed)
    for d in found:
        assert d.item in analysis.table1.columns
        table_cell = analysis.table1.cell(d.pair, d.item)
        assert table_cell == d.table1
        assert (table_cell == "n.s.") != (d.mixed == "n.s.") or table_cell.rstrip(
            "*"
        ) != d.mixed.rstrip("*")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.drop(columns="riddle"), "the mixed models need a 'riddle' column"),
        (lambda d: d.assign(riddle="riddle1"), "at least 2 levels of 'riddle'"),
        (lambda d: d.assign(riddle=np.where(d.index == d.index[3], "", d["riddle"])), "row"),
        (lambda d: d[d["condition"] != "LL"], "no answer in LL"),
        (lambda d: d.assign(rating=3.0), "ratings that vary"),
    ],
)
def test_data_the_models_cannot_use(change: Any, message: str) -> None:
    responses = read_responses(FIXTURES / "mixed_fixed.csv")
    rows = change(responses[responses["item"] == "funny"].copy())
    with pytest.raises(AnalysisError, match=message):
        mixed_models(rows)


def test_analyze_without_riddles_says_so() -> None:
    responses = read_responses(FIXTURES / "mixed_fixed.csv").drop(columns="riddle")
    with pytest.raises(AnalysisError, match="the mixed models need a 'riddle' column"):
        analyze(responses, mixed=True)
    assert not analyze(responses).mixed


def test_clmm_with_one_rating_value_is_an_error() -> None:
    responses = read_responses(FIXTURES / "mixed_fixed.csv")
    rows = responses[responses["item"] == "funny"].assign(rating=4.0)
    with pytest.raises(AnalysisError, match="at least 2 different ratings"):
        clmm(rows)


def test_exact_hessian_where_clmms_is_indefinite() -> None:
    from app.benchmarks.analysis import simulated_responses

    responses = simulated_responses(16, seed=23, riddles=8)
    responses = responses[np.random.default_rng(23).random(len(responses)) > 0.05]
    fit = clmm(responses[responses["item"] == "understood"])
    # summary(clmm(...)) with clmm's defaults: "Variance-covariance matrix of the parameters
    # is not defined" (all SEs NaN); its Hessian's finite differences are of a mode found to
    # 1e-4 only. With clmm.control(gradTol = 1e-10): Std. Error 0.7429573, 0.9204173, 0.9478241
    assert fit.hessian == "exact"
    np.testing.assert_allclose(fit.fixed["se"], [0.7429573, 0.9204173, 0.9478241], atol=1e-4)
    # cfit$beta: -0.1405849, 0.6907899, 1.2846912; logLik(cfit) = -80.5244408
    np.testing.assert_allclose(fit.fixed["estimate"], [-0.1405849, 0.6907899, 1.2846912], atol=1e-4)
    assert fit.loglik == pytest.approx(-80.5244408, abs=1e-6)


def test_laplace_gradient_equals_finite_differences(rng: np.random.Generator) -> None:
    responses = read_responses(FIXTURES / "mixed_rotate.csv")
    data, _ = ordinal_data(mixed_design(responses[responses["item"] == "boring"]))
    likelihood = LaplaceLikelihood(data)
    params = _start(data) + rng.normal(0.0, 0.3, data.n_parameters)
    params[-2:] = (1.2, 0.6)
    _, gradient = likelihood(params)
    step = 1e-5
    numeric = np.array(
        [
            (likelihood(params + step * e)[0] - likelihood(params - step * e)[0]) / (2 * step)
            for e in np.eye(len(params))
        ]
    )
    np.testing.assert_allclose(gradient, numeric, atol=1e-6)


def test_crossed_system_equals_dense_algebra(rng: np.random.Generator) -> None:
    for big, small in ((7, 3), (3, 7)):
        first = 1.0 + rng.uniform(0.5, 3.0, big)
        second = 1.0 + rng.uniform(0.5, 3.0, small)
        cross = rng.uniform(0.0, 0.4, (big, small))
        dense = np.block([[np.diag(first), cross], [cross.T, np.diag(second)]])
        system = crossed_system(first, second, cross)
        np.testing.assert_allclose(system.inverse(), np.linalg.inv(dense), atol=1e-12)
        assert system.log_det == pytest.approx(np.linalg.slogdet(dense)[1], abs=1e-12)
        right = rng.normal(size=(big + small, 2))
        np.testing.assert_allclose(system.solve(right), np.linalg.solve(dense, right), atol=1e-12)
    with pytest.raises(np.linalg.LinAlgError):
        crossed_system(np.ones(2), np.ones(1), np.full((2, 1), 2.0))
