"""render and play perform a laugh request in the voice asked for, as synth and laugh-audio do."""

from __future__ import annotations

import numpy as np

from app.commands.render import add_performance_options, performance_voice
from app.render.inputs import load_playable
from synthesis.resources import ASSETS

LAUGH = ASSETS / "laughs" / "reaction-short.json"


def test_the_voice_and_room_reach_the_sound() -> None:
    female = load_playable(LAUGH, sample_rate=16000)
    male = load_playable(LAUGH, sample_rate=16000, voice="male")
    dry = load_playable(LAUGH, sample_rate=16000, room="none")
    assert female.sound is not None
    assert male.sound is not None
    assert dry.sound is not None
    assert female.sound.shape == male.sound.shape == dry.sound.shape
    assert not np.allclose(female.sound, male.sound)
    assert not np.allclose(female.sound, dry.sound)
    # The lips follow the male voice's lower, different contour too.
    assert not np.allclose(female.animation.values, male.animation.values)


def test_the_options_parse_with_their_defaults() -> None:
    import argparse

    parser = argparse.ArgumentParser()
    add_performance_options(parser)
    defaults = parser.parse_args([])
    assert (performance_voice(defaults), defaults.room, defaults.seed) == ("female", "small", 0)
    assert defaults.agent == "female"
    chosen = parser.parse_args(["--voice", "male", "--room", "none"])
    assert (performance_voice(chosen), chosen.room) == ("male", "none")
    # the voice follows the agent's style unless --voice says otherwise
    assert performance_voice(parser.parse_args(["--agent", "male"])) == "male"
    mixed = parser.parse_args(["--agent", "male", "--voice", "female"])
    assert (mixed.agent, performance_voice(mixed)) == ("male", "female")
