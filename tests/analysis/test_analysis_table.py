"""Table 1: shape, cells, configurable columns and the four renderings."""

from __future__ import annotations

import csv
import dataclasses
import io

import pandas as pd
import pytest

from analysis import (
    AnalysisError,
    StudyAnalysis,
    Table1,
    analyze,
    make_table1,
    to_csv,
    to_html,
    to_latex,
    to_markdown,
)
from analysis.design import TABLE1_COLUMNS

PAPER_PAIRS = ("SL-SS", "LL-LS", "SS-LL", "SS-LS", "SL-LS", "SL-LL")


def test_paper_shape(study: StudyAnalysis) -> None:
    table = study.table1
    assert table.pairs == PAPER_PAIRS
    assert table.columns == TABLE1_COLUMNS
    assert table.method == "tukey-mv"


def test_cells_follow_the_chosen_method(study: StudyAnalysis) -> None:
    for item in study.table1.columns:
        posthoc = study.items[item].posthoc["tukey-mv"]
        for row in posthoc.itertuples():
            cell = study.table1.cell(f"{row.a}-{row.b}", item)
            if row.p_adj < 0.05:
                assert cell == row.higher + row.stars
                assert cell.rstrip("*") in (row.a, row.b)
            else:
                assert cell == "n.s."


def test_fixture_table_matches_expected_cells(study: StudyAnalysis) -> None:
    # checked against R: pairs(emmeans(fit, ~condition, model = "multivariate"), adjust = "tukey")
    assert study.table1.cell("LL-LS", "amusing") == "LL***"
    assert study.table1.cell("SL-LS", "cold") == "LS***"
    assert study.table1.cell("SL-LL", "warm") == "n.s."
    assert study.table1.cell("SL-LS", "warm") == "n.s."


def by_method(study: StudyAnalysis, method: str) -> dict[str, pd.DataFrame]:
    return {item: result.posthoc[method] for item, result in study.items.items()}


def test_pooled_method_finds_more(study: StudyAnalysis) -> None:
    pooled = make_table1(
        by_method(study, "tukey-pooled"), columns=TABLE1_COLUMNS, method="tukey-pooled"
    )
    assert pooled.method == "tukey-pooled"
    assert pooled.cell("SL-LS", "warm") == "SL*"


def test_any_items_as_columns(study: StudyAnalysis) -> None:
    table = make_table1(
        by_method(study, "holm"), columns=["funny", "spontaneous", "cold"], method="holm"
    )
    assert table.columns == ("funny", "spontaneous", "cold")
    assert "Funny" in to_markdown(table)


def test_analyze_takes_columns_and_method(responses: pd.DataFrame) -> None:
    subset = responses[responses["item"].isin(["funny", "cold"])]
    study = analyze(subset, posthoc="holm", columns=["cold", "funny"])
    assert study.table1.columns == ("cold", "funny")
    assert study.table1.method == "holm"
    default = analyze(subset)
    assert default.table1.columns == ("cold",)  # the paper's columns the data has


def test_unknown_column(study: StudyAnalysis) -> None:
    posthoc = by_method(study, "holm")
    with pytest.raises(AnalysisError, match="column\\(s\\) 'hot' not in the data"):
        make_table1(posthoc, columns=["warm", "hot"], method="holm")


def test_cells_must_fit() -> None:
    with pytest.raises(AnalysisError, match="one row per pair"):
        Table1(("warm",), ("SL-SS",), (("n.s.", "n.s."),), "holm")


def test_markdown(study: StudyAnalysis) -> None:
    lines = to_markdown(study.table1).splitlines()
    assert lines[0].startswith("| Conditions | Agent riddle liking | Stiff | Warm |")
    assert lines[1] == "|---|---|---|---|---|---|---|"
    assert [line.split(" | ")[0].strip("| ") for line in lines[2:]] == list(PAPER_PAIRS)


def test_latex_uses_booktabs(study: StudyAnalysis) -> None:
    text = to_latex(study.table1)
    assert text.startswith("\\begin{tabular}{lcccccc}\n\\toprule\n")
    assert "\\midrule" in text
    assert text.endswith("\\bottomrule\n\\end{tabular}\n")
    assert "LL$^{***}$" in text


def test_html_and_csv(study: StudyAnalysis) -> None:
    html = to_html(study.table1)
    assert html.count("<tr>") == 7
    assert '<td class="sig" title="SL-LS: d_z = ' in html
    assert '">LS***</td>' in html
    plain = to_html(dataclasses.replace(study.table1, notes=()))
    assert '<td class="sig">LS***</td>' in plain
    assert "title=" not in plain
    rows = list(csv.reader(io.StringIO(to_csv(study.table1))))
    assert rows[0] == ["pair", *TABLE1_COLUMNS]
    assert [row[0] for row in rows[1:]] == list(PAPER_PAIRS)


def test_notes_are_the_effect_sizes(study: StudyAnalysis) -> None:
    table = study.table1
    warm = study.items["warm"].effects.set_index(["a", "b"]).loc[("LL", "LS")]
    expected = f"d_z = {warm['d_z']:.2f} [{warm['ci_low']:.2f}, {warm['ci_high']:.2f}]"
    assert table.notes[table.pairs.index("LL-LS")][table.columns.index("warm")] == expected
    with pytest.raises(AnalysisError, match="Table 1 notes must be one row per pair"):
        dataclasses.replace(table, notes=(("x",),))
