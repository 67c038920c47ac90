"""The demo's reactions laugh in the study's laughter voice (``[agent] laugh_voice``)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import parselmouth
import pytest

from app.demo.reactions import SAMPLE_RATE, make_clip
from app.demo.studies import STUDY
from experiment.config import load_config
from synthesis.bundle import default_model


@pytest.mark.slow
def test_the_demo_laughs_in_the_study_voice(tmp_path: Path) -> None:
    config = load_config(STUDY)
    model = default_model()
    f0 = {}
    for voice in ("female", "male"):
        chosen = replace(config, agent=replace(config.agent, laugh_voice=voice))
        clip = make_clip("LL", model, tmp_path, config=chosen)
        ((_, laugh),) = clip.sounds
        pitch = parselmouth.Sound(laugh, SAMPLE_RATE).to_pitch(
            time_step=0.01, pitch_floor=75, pitch_ceiling=1000
        )
        frequency = pitch.selected_array["frequency"]
        f0[voice] = float(np.median(frequency[frequency > 0]))
    assert f0["female"] > 1.3 * f0["male"]
