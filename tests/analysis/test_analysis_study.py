"""The whole-study analysis: exclusions, item order, the JSON document."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from analysis import AnalysisError, Exclusion, StudyAnalysis, analyze, to_json_dict
from analysis.cases import item_ratings
from analysis.design import ITEMS


def test_items_in_questionnaire_order(study: StudyAnalysis) -> None:
    assert list(study.items) == list(ITEMS)
    assert len(study.participants) == 24


def test_exclusions_say_who_and_why(study: StudyAnalysis) -> None:
    assert set(study.exclusions) == {
        Exclusion("agent_liking", "P17", "no answer for SS"),
        Exclusion("warm", "P05", "no answer for LS"),
        Exclusion("stiff", "P21", "no answer for LL"),
        Exclusion("boring", "P12", "no answer for SL, LL"),
        Exclusion("cold", "P09", "no answer for SS"),  # a blank rating
    }
    assert study.items["warm"].n == 23
    assert "P05" not in study.items["warm"].ratings.participants
    assert study.items["funny"].n == 24  # dropped from the item only


def test_participant_without_any_answer_for_an_item(responses: pd.DataFrame) -> None:
    fewer = responses[~((responses["participant"] == "P02") & (responses["item"] == "funny"))]
    funny = item_ratings(fewer)["funny"]
    assert funny.exclusions == (Exclusion("funny", "P02", "no answer for this item"),)
    assert funny.n == 23
    assert funny.ratings.shape == (23, 4)


def test_too_few_complete_participants(responses: pd.DataFrame) -> None:
    kept = responses["participant"].isin(["P01", "P02", "P03"])
    with pytest.raises(AnalysisError, match="item 'funny': 3 participant"):
        analyze(responses[kept])


def test_unknown_posthoc(responses: pd.DataFrame) -> None:
    with pytest.raises(AnalysisError, match="posthoc method 'bonferroni'"):
        analyze(responses, posthoc="bonferroni")  # type: ignore[arg-type]


def test_json_document_has_exactly_the_contract_shape(study: StudyAnalysis) -> None:
    document = json.loads(json.dumps(to_json_dict(study), allow_nan=False))
    assert set(document) == {"posthoc_method", "items", "table1"}
    assert document["posthoc_method"] == "tukey-mv"
    assert set(document["items"]) == set(ITEMS)
    for item, entry in document["items"].items():
        assert set(entry) == {"n", "means", "anova", "friedman", "posthoc"}
        assert isinstance(entry["n"], int)
        assert list(entry["means"]) == ["SS", "SL", "LS", "LL"]
        assert set(entry["anova"]) == {
            "F",
            "df1",
            "df2",
            "p",
            "np2",
            "eps_gg",
            "p_gg",
            "mauchly_W",
            "mauchly_p",
        }
        assert set(entry["friedman"]) == {"chi2", "p"}
        pairs = [(row["a"], row["b"]) for row in entry["posthoc"]]
        assert pairs == [
            ("SL", "SS"),
            ("LL", "LS"),
            ("SS", "LL"),
            ("SS", "LS"),
            ("SL", "LS"),
            ("SL", "LL"),
        ]
        for row in entry["posthoc"]:
            assert set(row) == {"a", "b", "diff", "p_adj", "higher"}
            means = entry["means"]
            assert row["diff"] == pytest.approx(means[row["a"]] - means[row["b"]])
        assert entry["anova"]["F"] == study.items[item].anova["F"].iloc[0]
    table = document["table1"]
    assert set(table) == {"columns", "rows"}
    assert table["columns"] == ["agent_liking", "stiff", "warm", "boring", "amusing", "cold"]
    assert [row["pair"] for row in table["rows"]] == [
        "SL-SS",
        "LL-LS",
        "SS-LL",
        "SS-LS",
        "SL-LS",
        "SL-LL",
    ]
    for row in table["rows"]:
        assert set(row) == {"pair", "cells"}
        assert list(row["cells"]) == table["columns"]


def test_json_turns_nan_into_null() -> None:
    rows = [
        {"participant": f"p{p}", "condition": c, "item": "warm", "rating": 3}
        for p in range(5)
        for c in ("SS", "SL", "LS", "LL")
    ]
    study = analyze(pd.DataFrame(rows).astype({"rating": float}))
    document = to_json_dict(study)
    anova = document["items"]["warm"]["anova"]  # type: ignore[index]
    assert anova["F"] is None
    json.dumps(document, allow_nan=False)
