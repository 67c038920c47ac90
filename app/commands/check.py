"""``laughlab check CONFIG [--db STUDY.db] [--simulation]``: is everything ready for a session?"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "check",
        help="check a study and its database before the first session",
        description=(
            "Checks everything a session of the study needs before its first trial: the study "
            "file, the agent's espeak-ng voice, the riddle recordings and label files, the "
            "reaction laughs, and the study database (that it belongs to the study, that the "
            "design has not changed, that it may be written, who is in a session now). Prints "
            "what was checked; the first problem is one error line (exit status 2)."
        ),
    )
    parser.add_argument("config", type=Path, help="study configuration (.toml)")
    parser.add_argument("--db", type=Path, help="study database (default: the study's database)")
    parser.add_argument(
        "--simulation",
        action="store_true",
        help="check the scripted participants' voices too (laughlab simulate)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from experiment.check import check_study
    from experiment.config import load_config

    config = load_config(args.config)
    database = args.db if args.db is not None else config.database
    for line in check_study(config, database=database, simulation=args.simulation):
        print(line)
    print("ok: a session of this study can start")
    return 0
