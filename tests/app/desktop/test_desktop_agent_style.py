"""The desktop window draws the study's agent (``[agent] style``)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from app.desktop import DesktopApp, DesktopOptions, run_desktop
from experiment.config import StudyConfig


@pytest.mark.slow
@pytest.mark.usefixtures("display")
def test_the_window_draws_the_study_agent(quick_config: StudyConfig, tmp_path: Path) -> None:
    drawn: list[str] = []

    def look_then_leave(app: DesktopApp) -> None:
        drawn.append(app.window.renderer.model.style.name)
        app.request_stop()  # on the setup screen: closes at once

    male = replace(quick_config, agent=replace(quick_config.agent, style="male"))
    options = DesktopOptions(cache=tmp_path / "speech", vsync=False, size=(320, 180))
    result = run_desktop(male, "P01", tmp_path / "study.db", options, hook=look_then_leave)
    assert result.outcome == "cancelled"
    assert set(drawn) == {"male"}
