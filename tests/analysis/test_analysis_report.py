"""The report files: the HTML document, Table 1's files and the long result tables."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from analysis import StudyAnalysis, write_report
from analysis.report import ANOVA_TABLE_COLUMNS, POSTHOC_TABLE_COLUMNS

EXPECTED_FILES = {
    "report.html",
    "table1.md",
    "table1.tex",
    "table1.html",
    "table1.csv",
    "anova.csv",
    "posthoc.csv",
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
