"""Power by simulation: the ordinal models, the false-positive check, power and determinism."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import AnalysisError
from analysis.cases import item_ratings
from analysis.design import CONDITIONS, ITEMS, PAIRS
from analysis.posthoc import stars
from analysis.power import (
    SIGNIFICANCE,
    check_options,
    clopper_pearson,
    simulate_power,
    smallest_participants,
)
from analysis.power_model import (
    RatingModel,
    discretised_normal,
    fit_pilot,
    moments_model,
    pilot_models,
)
from analysis.power_spec import parse_effect_sizes, read_effect_sizes, read_pilot

ASSETS = Path(__file__).resolve().parents[2] / "assets" / "power"


def null_model(item: str, ratings: np.ndarray) -> RatingModel:
    """A pilot with no effect: every participant's ratings in all 24 orders of the conditions.

    Each condition then has the same rating distribution and every pair the same covariance.
    """
    rows = [row[list(order)] for row in ratings for order in itertools.permutations(range(4))]
    return fit_pilot(np.array(rows), item)


@pytest.fixture(scope="module")
def null_models(responses: pd.DataFrame) -> dict[str, RatingModel]:
    per_item = item_ratings(responses)
    return {item: null_model(item, per_item[item].ratings) for item in ("warm", "cold", "stiff")}


def test_pilot_model_reproduces_the_pilot(responses: pd.DataFrame) -> None:
    per_item = item_ratings(responses)
    for item, model in pilot_models(responses).items():
        ratings = per_item[item].ratings
        assert np.allclose(model.means, ratings.mean(axis=0), rtol=0, atol=1e-12), item
        shares = [[np.mean(ratings[:, c] == r) for r in range(1, 6)] for c in range(4)]
        assert np.allclose(model.probabilities, shares, rtol=0, atol=1e-12), item
        covariance = np.cov(ratings, rowvar=False, ddof=0)
        assert np.allclose(model.covariance, covariance, rtol=0, atol=1e-9), item


def test_simulated_ratings_stay_ordinal_and_follow_the_model(responses: pd.DataFrame) -> None:
    model = pilot_models(responses)["warm"]
    ratings = model.simulate(50, 400, np.random.default_rng(1))
    assert ratings.shape == (400, 50, 4)
    assert np.issubdtype(ratings.dtype, np.integer)
    assert ratings.min() >= 1
    assert ratings.max() <= 5
    flat = ratings.reshape(-1, 4).astype(float)
    assert np.allclose(flat.mean(axis=0), model.means, atol=0.02)
    assert np.allclose(np.cov(flat, rowvar=False), model.covariance, atol=0.03)


def test_ratings_a_pilot_never_gave_are_never_simulated() -> None:
    pilot = np.array([[2, 3, 4, 5], [3, 3, 5, 5], [2, 4, 4, 4], [3, 5, 5, 4], [2, 3, 4, 5]])
    model = fit_pilot(pilot, "warm")
    ratings = model.simulate(30, 50, np.random.default_rng(2))
    for condition in range(4):
        assert set(np.unique(ratings[:, :, condition])) <= set(pilot[:, condition])


def test_moments_model_has_the_given_means_sds_and_correlation() -> None:
    means = {"SS": 2.2, "SL": 3.0, "LS": 3.7, "LL": 4.4}
    sds = {"SS": 0.9, "SL": 1.2, "LS": 0.8, "LL": 0.7}
    model = moments_model("cold", means, sds, 0.35)
    assert np.allclose(model.means, list(means.values()), atol=1e-9)
    covariance = model.covariance
    assert np.allclose(np.sqrt(np.diag(covariance)), list(sds.values()), atol=1e-9)
    correlation = covariance / np.sqrt(np.outer(np.diag(covariance), np.diag(covariance)))
    assert np.allclose(correlation[np.triu_indices(4, 1)], 0.35, atol=1e-9)


def test_impossible_moments_are_refused() -> None:
    with pytest.raises(AnalysisError, match=r"mean=4\.5 with sd=2"):
        discretised_normal(4.5, 2.0)


def test_no_effect_pilot_has_no_direction(null_models: dict[str, RatingModel]) -> None:
    result = simulate_power(null_models, participants=(8,), simulations=10, seed=3)
    assert all(pair.direction is None for item in result.items.values() for pair in item.pairs)


# Familywise false-positive rate per item with no effect, 4000 studies per size: the 99 %
# Clopper-Pearson interval's lower end is at most 5 % (within Monte-Carlo error).
# Ungated, tukey-pooled is exact here (the no-effect pilot is spherical: the interval holds 5 %),
# holm and tukey-independent are conservative, and tukey-mv is not (the test after next).
@pytest.mark.parametrize(
    ("method", "participants"),
    [("holm", (8, 16, 48)), ("tukey-pooled", (8, 16, 48)), ("tukey-independent", (8, 16, 48))],
)
def test_no_effect_familywise_false_positives_at_most_5_percent(
    null_models: dict[str, RatingModel], method: str, participants: tuple[int, ...]
) -> None:
    simulations = 4000
    result = simulate_power(
        null_models,
        participants=participants,
        simulations=simulations,
        posthoc=method,  # type: ignore[arg-type]
        gate="none",
        seed=17,
    )
    for item, power in result.items.items():
        low, high = clopper_pearson(power.familywise, simulations, confidence=0.99).T
        assert np.all(low <= 0.05), (item, method, result.rate(power.familywise))
        if method == "tukey-pooled":
            assert np.all(high >= 0.05), (item, result.rate(power.familywise))


def test_default_gated_tukey_mv_holds_5_percent(null_models: dict[str, RatingModel]) -> None:
    # The command's default: tukey-mv stars only in studies whose RM-ANOVA is significant (the
    # paper's procedure). With no effect, spherical (the pilot's ratings in all orders) or not
    # (conditions with the same mean but sds from 0.6 to 1.6), the familywise rate stays at or
    # below 5 %: gating makes it at most the ANOVA's own rate (measured 2.2-3.8 %).
    same = dict.fromkeys(CONDITIONS, 3.5)
    spread = dict(zip(CONDITIONS, (0.6, 1.0, 1.3, 1.6), strict=True))
    one_wide = dict(zip(CONDITIONS, (0.8, 0.8, 0.8, 1.6), strict=True))
    models = {
        **null_models,
        "funny": moments_model("funny", same, spread, 0.5),
        "boring": moments_model("boring", same, one_wide, 0.2),
    }
    simulations = 4000
    result = simulate_power(models, participants=(8, 16, 48), simulations=simulations, seed=17)
    assert result.posthoc_method == "tukey-mv"
    assert result.gate == "anova"
    for item, power in result.items.items():
        low, _ = clopper_pearson(power.familywise, simulations, confidence=0.99).T
        assert np.all(low <= 0.05), (item, result.rate(power.familywise))
        assert np.all(power.familywise <= power.anova), item


def test_ungated_tukey_mv_is_liberal_with_few_participants(
    null_models: dict[str, RatingModel],
) -> None:
    # Each pair's own error term with n − 1 df is not what the studentized range assumes (one
    # error term for all pairs): with 8 participants ungated tukey-mv's familywise rate is about
    # 7 % (6.8–7.1 % at 20,000 studies of other no-effect models; normal data give 6.7 %), with
    # 48 about 5.3 % (5.2–5.5 %). This is why the command gates by default.
    simulations = 4000
    result = simulate_power(
        null_models, participants=(8, 48), simulations=simulations, gate="none", seed=17
    )
    for item, power in result.items.items():
        low, high = clopper_pearson(power.familywise, simulations, confidence=0.99).T
        assert low[0] > 0.05, (item, result.rate(power.familywise))
        assert high[1] < 0.07, (item, result.rate(power.familywise))


def test_strong_effect_gives_power_near_one() -> None:
    model = moments_model(
        "warm", {"SS": 2.0, "SL": 4.0, "LS": 2.0, "LL": 4.0}, dict.fromkeys(CONDITIONS, 0.8), 0.5
    )
    result = simulate_power({"warm": model}, participants=(16,), simulations=300, seed=5)
    pairs = {pair.pair: pair for pair in result.items["warm"].pairs}
    for name, higher in (("SL-SS", "SL"), ("LL-LS", "LL"), ("SL-LS", "SL"), ("SS-LL", "LL")):
        assert pairs[name].direction == higher
        assert result.rate(pairs[name].hits)[0] >= 0.99
        assert pairs[name].opposite[0] == 0
    assert pairs["SL-LL"].direction is None  # equal means: hits count either direction
    assert result.rate(result.items["warm"].anova)[0] >= 0.99
    assert result.smallest_n("warm", "SL-SS") == 16


def test_same_seed_same_counts_whatever_the_workers(responses: pd.DataFrame) -> None:
    models = {item: model for item, model in pilot_models(responses).items() if item in ITEMS[:3]}
    options = {"participants": (8, 16), "simulations": 600, "seed": 11}
    one = simulate_power(models, workers=1, **options)  # type: ignore[arg-type]
    two = simulate_power(models, workers=2, **options)  # type: ignore[arg-type]
    other = simulate_power(models, workers=1, **{**options, "seed": 12})  # type: ignore[arg-type]
    alone = simulate_power(models, workers=1, **{**options, "participants": (16,)})  # type: ignore[arg-type]
    for item in models:
        for a, b, d in zip(
            one.items[item].pairs, two.items[item].pairs, alone.items[item].pairs, strict=True
        ):
            assert np.array_equal(a.hits, b.hits)
            assert np.array_equal(a.opposite, b.opposite)
            assert a.hits[1] == d.hits[0]  # a size does not depend on the others simulated
        assert np.array_equal(one.items[item].familywise, two.items[item].familywise)
    assert any(
        not np.array_equal(a.hits, c.hits)
        for item in models
        for a, c in zip(one.items[item].pairs, other.items[item].pairs, strict=True)
    )


def test_significance_is_table1s_star() -> None:
    assert stars(np.nextafter(SIGNIFICANCE, 0)) == "*"
    assert stars(SIGNIFICANCE) == ""


def test_clopper_pearson_and_smallest_n() -> None:
    low, high = clopper_pearson(np.array([0, 10, 5]), 10).T
    assert low[0] == 0.0
    assert high[1] == 1.0
    assert high[0] == pytest.approx(1 - 0.025 ** (1 / 10), abs=1e-12)
    assert low[2] == pytest.approx(0.187086, abs=1e-6)  # binom.test(5, 10)$conf.int
    assert smallest_participants((8, 12, 16, 24), np.array([0.5, 0.85, 0.9, 0.95])) == 16
    assert smallest_participants((8, 16), np.array([0.5, 0.7])) is None


@pytest.mark.parametrize(
    ("participants", "simulations", "posthoc", "message"),
    [
        ((), 10, "tukey-mv", "at least one"),
        ((8, 3), 10, "tukey-mv", "participants=3 must be >= 4"),
        ((8, 8), 10, "tukey-mv", "repeat"),
        ((8,), 0, "tukey-mv", "simulations=0 must be >= 1"),
        ((8,), 10, "bonferroni", "not one of"),
    ],
)
def test_bad_options(
    participants: tuple[int, ...], simulations: int, posthoc: str, message: str
) -> None:
    with pytest.raises(AnalysisError, match=message):
        check_options(participants, simulations, posthoc)


def test_paper_effect_sizes_file() -> None:
    models = read_pilot(ASSETS / "paper-2014.toml")
    assert tuple(models) == ITEMS
    assert np.allclose(models["warm"].means, [3.0, 3.3, 2.5, 3.4], atol=1e-9)
    assert np.allclose(np.diag(models["warm"].covariance), 1.0, atol=1e-9)
    assert len(PAIRS) == 6


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[items.warm\n", "not a readable TOML file"),
        ("sd = 1\n", "no \\[items.NAME\\] table"),
        ("[items.hot]\nmeans = {SS=3, SL=3, LS=3, LL=3}\n", "'hot' is not one of"),
        ("[items.warm]\nmeans = {SS=3, SL=3, LS=3}\n", "items.warm.means has no LL"),
        ("[items.warm]\nmeans = {SS=3, SL=5, LS=3, LL=3}\n", "items.warm.means.SL=5 must be"),
        ("[items.warm]\nmeans = 3\n", "must be a table"),
        ("[items.warm]\nmeans = {SS=3, SL=3, LS=3, LL='a'}\n", "items.warm.means.LL='a'"),
        ("sd = 0\n[items.warm]\nmeans = {SS=3, SL=3, LS=3, LL=3}\n", "sd=0 must be > 0"),
        ("correlation = -0.5\n[items.warm]\nmeans = {SS=3, SL=3, LS=3, LL=3}\n", "(-1/3, 1)"),
        (
            "[items.warm]\nmeans = {SS=3, SL=3, LS=3, LL=3}\nmean = 2\n",
            "unknown key items.warm.mean",
        ),
        ("[items.warm]\nmeans = {SS=4.9, SL=3, LS=3, LL=3}\nsd = 1.5\n", "condition SS: mean=4.9"),
    ],
)
def test_bad_effect_size_files(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "effects.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(AnalysisError, match=message) as raised:
        read_effect_sizes(path)
    assert str(raised.value).startswith(f"{path}: ")


def test_effect_sizes_per_condition_sd() -> None:
    models = parse_effect_sizes(
        {
            "correlation": 0.2,
            "items": {
                "cold": {
                    "means": {"SS": 2.0, "SL": 2.5, "LS": 3.0, "LL": 2.0},
                    "sd": {"SS": 0.8, "SL": 0.9, "LS": 1.0, "LL": 0.8},
                }
            },
        }
    )
    assert np.allclose(np.sqrt(np.diag(models["cold"].covariance)), [0.8, 0.9, 1.0, 0.8])
