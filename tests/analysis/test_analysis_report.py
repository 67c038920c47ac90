"""The report files: the HTML document, Table 1's files and the long result tables."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from analysis import StudyAnalysis, analyze, read_responses, write_report
from analysis.report import (
    ANOVA_TABLE_COLUMNS,
    EFFECTS_TABLE_COLUMNS,
    MIXED_CONTRASTS_COLUMNS,
    MIXED_TABLE_COLUMNS,
    POSTHOC_TABLE_COLUMNS,
)

EXPECTED_FILES = {
    "report.html",
    "table1.md",
    "table1.tex",
    "table1.html",
    "table1.csv",
    "anova.csv",
    "posthoc.csv",
    "effects.csv",
    "condition_means.png",
    "interactions.png",
}


@pytest.fixture(scope="module")
def report_folder(study: StudyAnalysis, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report") / "nested"
    write_report(study, out, source="study.csv")
    return out


def test_every_file_is_written(report_folder: Path) -> None:
    assert {path.name for path in report_folder.iterdir()} == EXPECTED_FILES


def test_html_is_self_contained(report_folder: Path) -> None:
    text = (report_folder / "report.html").read_text(encoding="utf-8")
    assert text.count('src="data:image/png;base64,') == 2
    assert "http://" not in text
    assert "https://" not in text
    assert "<link" not in text


def test_html_states_the_method_and_exclusions(report_folder: Path) -> None:
    text = (report_folder / "report.html").read_text(encoding="utf-8")
    assert "Table 1's stars come from the <code>tukey-mv</code> post-hoc method" in text
    assert "emmeans model = &quot;multivariate&quot;" in text
    assert "Wilcoxon" in text
    assert "5 participant–item exclusion(s)" in text
    for participant in ("P05", "P09", "P12", "P17", "P21"):
        assert f'<td class="text">{participant}</td>' in text
    assert "no answer for SL, LL" in text
    assert "24 participants from <code>study.csv</code>" in text


def test_anova_csv(report_folder: Path, study: StudyAnalysis) -> None:
    table = pd.read_csv(report_folder / "anova.csv")
    assert tuple(table.columns) == ANOVA_TABLE_COLUMNS
    assert len(table) == 9 * 4
    warm = table[(table["item"] == "warm") & (table["source"] == "condition")].iloc[0]
    assert warm["F"] == pytest.approx(study.items["warm"].anova["F"].iloc[0], rel=1e-9)
    assert warm["friedman_chi2"] == pytest.approx(7.17391304347826, rel=1e-9)


def test_posthoc_csv(report_folder: Path) -> None:
    table = pd.read_csv(report_folder / "posthoc.csv", keep_default_na=False)
    assert tuple(table.columns) == POSTHOC_TABLE_COLUMNS
    assert len(table) == 9 * 5 * 6
    assert set(table["method"]) == {
        "tukey-mv",
        "tukey-pooled",
        "holm",
        "tukey-independent",
        "wilcoxon-holm",
    }
    assert set(table.loc[table["table1"].astype(str) == "True", "method"]) == {"tukey-mv"}


def test_table1_files_agree(report_folder: Path, study: StudyAnalysis) -> None:
    markdown = (report_folder / "table1.md").read_text(encoding="utf-8")
    assert "| LL-LS | LL** |" in markdown
    csv_table = pd.read_csv(report_folder / "table1.csv")
    assert csv_table.set_index("pair").loc["LL-LS", "amusing"] == study.table1.cell(
        "LL-LS", "amusing"
    )


def test_effect_sizes_in_the_report_and_on_hover(report_folder: Path, study: StudyAnalysis) -> None:
    effects = pd.read_csv(report_folder / "effects.csv")
    assert tuple(effects.columns) == EFFECTS_TABLE_COLUMNS
    assert len(effects) == 9 * 6
    text = (report_folder / "report.html").read_text(encoding="utf-8")
    assert "<h2>Effect sizes: Cohen's d_z per pair</h2>" in text
    assert "<th>η²G</th>" in text
    warm = study.items["warm"].effects.iloc[1]  # LL-LS
    hover = f'title="LL-LS: d_z = {warm["d_z"]:.2f} [{warm["ci_low"]:.2f}, {warm["ci_high"]:.2f}]"'
    assert hover in (report_folder / "table1.html").read_text(encoding="utf-8")
    assert hover in text
    assert "mixed.csv" not in {path.name for path in report_folder.iterdir()}


@pytest.fixture(scope="module")
def mixed_folder(study_csv: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three items of the rotating-riddle study, with the mixed models (one fit singular)."""
    responses = read_responses(study_csv.with_name("mixed_rotate.csv"))
    kept = responses[responses["item"].isin(["spontaneous", "warm", "agent_liking"])]
    out = tmp_path_factory.mktemp("mixed")
    write_report(analyze(kept, mixed=True), out, source="mixed_rotate.csv")
    return out


def test_mixed_model_files(mixed_folder: Path) -> None:
    terms = pd.read_csv(mixed_folder / "mixed.csv")
    assert tuple(terms.columns) == MIXED_TABLE_COLUMNS
    # per item: the LMM's 4 terms, the CLMM's 4 thresholds and 3 terms
    assert len(terms) == 3 * (4 + 4 + 3)
    spontaneous = terms[(terms["item"] == "spontaneous") & (terms["model"] == "lmm")]
    assert spontaneous["singular"].all()
    assert (spontaneous["var_riddle"] == 0).all()
    contrasts = pd.read_csv(mixed_folder / "mixed_contrasts.csv", keep_default_na=False)
    assert tuple(contrasts.columns) == MIXED_CONTRASTS_COLUMNS
    assert len(contrasts) == 3 * 2 * 6


def test_mixed_model_section(mixed_folder: Path) -> None:
    text = (mixed_folder / "report.html").read_text(encoding="utf-8")
    assert "Mixed models: participants and riddles as random effects" in text
    assert "<code>rating ~ condition + (1 | participant) + (1 | riddle)</code>" in text
    assert "Against Table 1's stars (tukey-mv):" in text
    assert text.count('<span class="singular">singular fit</span>') >= 1
    for label in ("Spontaneous", "Warm", "Agent riddle liking"):
        assert f"<h3>{label}</h3>" in text
    assert "Pairs by the three analyses" in text
