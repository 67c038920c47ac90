"""``laughlab listen WAV [--json] [--config C]``: the live listener trigger over a recording."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "listen",
        help="run the listener trigger over a recording",
        description=(
            "Feeds a recording of a told riddle (question, pause, answer) frame by frame through "
            "the same listener the live session uses; prints the speech segments it found and "
            "when the agent would react (seconds from the start of the file)."
        ),
    )
    parser.add_argument("wav", type=Path, help="recording (WAV or any format Praat reads)")
    parser.add_argument("--config", type=Path, help="study configuration whose [listener] to use")
    parser.add_argument("--json", action="store_true", help='print {"segments", "trigger_s"}')
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from experiment.config import ListenerConfig, load_config
    from experiment.errors import ExperimentError
    from experiment.listener import listen_samples
    from synthesis.audio import read_audio
    from synthesis.errors import SynthesisError

    listener = load_config(args.config).listener if args.config else ListenerConfig()
    try:
        samples, rate = read_audio(args.wav)
    except SynthesisError as error:
        raise ExperimentError(str(error)) from None
    result = listen_samples(samples, rate, listener)
    if args.json:
        print(json.dumps(result.to_json_dict()))
        return 0
    for start, end in result.segments:
        print(f"speech {start:7.3f} – {end:7.3f} s")
    trigger = result.trigger
    if trigger is None:
        print("no trigger: the recording ended before the end of an answer")
    else:
        print(f"trigger {trigger.time_s:.3f} s ({trigger.reason.replace('_', ' ')})")
    return 0
