"""The live agent: idle motion under the current performance, combined like the realizer's."""

from __future__ import annotations

import numpy as np

from app.agent.model import build_agent
from app.desktop.performer import Cue, LiveAgent


def test_a_blink_over_half_closed_eyes_shuts_them_and_no_further() -> None:
    agent = LiveAgent(build_agent(), seed=3)
    names = ("close_t_l_eyelid", "open_jaw")
    values = np.tile([600.0, 300.0], (250, 1))
    agent.start(Cue(names, values, 25.0))
    times = np.arange(0.0, 10.0, 0.01)
    lids = np.array([agent.values(t, t)["close_t_l_eyelid"] for t in times])
    jaw = np.array([agent.values(t, t)["open_jaw"] for t in times])
    assert lids.min() >= 600.0  # the performance's half-closed eyes hold between blinks
    assert lids.max() == 1024.0  # a blink shuts them
    np.testing.assert_allclose(jaw, 300.0)  # other channels add (idle has no jaw)
    agent.start(None)
    assert set(agent.values(1.0, 0.0)) == set(agent.idle.channels)
