"""``laughlab export STUDY.db --out RESPONSES.csv``: the tidy responses of a study database."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "export",
        help="write a study database's responses as a tidy CSV",
        description=(
            "One row per answer: participant, condition, item, rating, then order, position, "
            "role, expression, riddle, rt_s and answered_at (the responses view of the database)."
        ),
    )
    parser.add_argument("db", type=Path, help="study database")
    parser.add_argument("--out", type=Path, required=True, help="output .csv file")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from experiment.storage import response_rows, write_responses_csv

    rows = response_rows(args.db)
    write_responses_csv(rows, args.out, database=args.db)
    participants = len({row[0] for row in rows})
    print(f"wrote {args.out} ({len(rows)} answers of {participants} participants)")
    return 0
