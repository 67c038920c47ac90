"""Effect sizes against R: afex's generalized η² and Cohen's d_z with its noncentral-t interval.

R's values are in the mixed-model goldens (tests/fixtures/analysis/mixed_reference.R, the
``effects`` entry of each item), computed on the complete cases as the ANOVA uses them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from analysis import AnalysisError, analyze, cohens_dz, read_responses
from analysis.design import ITEMS, PAIRS
from analysis.effects import EFFECT_COLUMNS, noncentral_interval, paired_effects_wide

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "analysis"
GOLDENS = {"mixed_fixed": "mixed_fixed.json", "mixed_rotate": "mixed_rotate.json"}
GOLDENS["study"] = "study_mixed.json"
TOLERANCE = 1e-9


@pytest.fixture(scope="module", params=list(GOLDENS))
def study_and_reference(request: pytest.FixtureRequest) -> tuple[Any, dict[str, Any]]:
    name = request.param
    reference = json.loads((FIXTURES / GOLDENS[name]).read_text(encoding="utf-8"))["items"]
    return analyze(read_responses(FIXTURES / f"{name}.csv")), reference


def test_generalized_eta_squared_matches_afex(
    study_and_reference: tuple[Any, dict[str, Any]],
) -> None:
    study, reference = study_and_reference
    for item in ITEMS:
        result, r = study.items[item], reference[item]["effects"]
        assert result.n == r["n"]
        # anova(aov_ez("participant", "rating", d, within = "condition"), es = "ges")$ges
        assert result.anova["ges"].iloc[0] == pytest.approx(r["ges"], abs=TOLERANCE), item
        # anova(aov_ez(..., within = c("role", "expression")), es = "ges")$ges
        assert list(result.factorial["source"]) == r["factorial"]["effect"]
        np.testing.assert_allclose(result.factorial["ges"], r["factorial"]["ges"], atol=TOLERANCE)
        assert (result.anova["ges"] <= result.anova["np2"] + 1e-12).all()


def test_dz_and_interval_match_r(study_and_reference: tuple[Any, dict[str, Any]]) -> None:
    study, reference = study_and_reference
    for item in ITEMS:
        effects, r = study.items[item].effects, reference[item]["effects"]["dz"]
        assert tuple(effects.columns) == EFFECT_COLUMNS
        assert list(zip(effects["a"], effects["b"], strict=True)) == list(PAIRS)
        # x <- rating(a) - rating(b); mean(x) / sd(x)
        np.testing.assert_allclose(effects["d_z"], r["d_z"], atol=TOLERANCE)
        # uniroot(function(ncp) pt(t, n - 1, ncp) - 0.975 (0.025), ...)$root / sqrt(n)
        np.testing.assert_allclose(effects["ci_low"], r["ci_low"], atol=1e-8)
        np.testing.assert_allclose(effects["ci_high"], r["ci_high"], atol=1e-8)


def test_interval_covers_by_definition() -> None:
    low, high = noncentral_interval(2.5, 19)
    assert stats.nct.cdf(2.5, 19, low) == pytest.approx(0.975, abs=1e-10)
    assert stats.nct.cdf(2.5, 19, high) == pytest.approx(0.025, abs=1e-10)
    assert low < 2.5 < high
    narrow = noncentral_interval(2.5, 19, level=0.5)
    assert low < narrow[0] < narrow[1] < high
    assert noncentral_interval(-2.5, 19) == pytest.approx((-high, -low), abs=1e-9)
    with pytest.raises(AnalysisError, match=r"level=1\.5"):
        noncentral_interval(1.0, 10, level=1.5)


def test_long_format_and_degenerate_pairs() -> None:
    rows = [
        {"participant": f"p{p}", "condition": c, "rating": r}
        for p, ratings in enumerate([(3, 4, 2, 5), (2, 4, 1, 4), (3, 5, 2, 4), (4, 4, 3, 5)])
        for c, r in zip(("SS", "SL", "LS", "LL"), ratings, strict=True)
    ]
    effects = cohens_dz(pd.DataFrame(rows))
    wide = np.array([[3, 4, 2, 5], [2, 4, 1, 4], [3, 5, 2, 4], [4, 4, 3, 5]], dtype=float)
    pd.testing.assert_frame_equal(effects, paired_effects_wide(wide))
    # SL - SS differences: 1, 2, 2, 0 -> d_z = 1.25 / sd
    differences = wide[:, 1] - wide[:, 0]
    assert effects["d_z"].iloc[0] == pytest.approx(differences.mean() / differences.std(ddof=1))
    constant = paired_effects_wide(np.tile([3.0, 3.0, 4.0, 2.0], (5, 1)))
    assert constant[["d_z", "ci_low", "ci_high"]].isna().all().all()
