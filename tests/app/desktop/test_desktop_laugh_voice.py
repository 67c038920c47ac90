"""The session's laughs are voiced in the study's laughter voice (``[agent] laugh_voice``)."""

from __future__ import annotations

import numpy as np
import parselmouth

from app.desktop.media import laughing
from experiment.config import LAUGHS
from synthesis.bundle import default_model


def test_the_session_laughs_in_the_chosen_voice() -> None:
    model = default_model()
    f0 = {}
    for voice in ("female", "male"):
        cue = laughing(LAUGHS / "reaction-short.json", model, sample_rate=16000, voice=voice)
        assert cue.sound is not None
        pitch = parselmouth.Sound(cue.sound.astype(np.float64), 16000).to_pitch(
            time_step=0.01, pitch_floor=75, pitch_ceiling=1000
        )
        frequency = pitch.selected_array["frequency"]
        f0[voice] = float(np.median(frequency[frequency > 0]))
    assert f0["female"] > 1.3 * f0["male"]
