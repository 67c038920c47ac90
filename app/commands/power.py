"""``laughlab power --pilot DATA [--participants 8,16,24,32,48] [--simulations 2000] ...``.

Power of the study design by simulation (see :mod:`analysis.power`): per item and condition
pair, how often a study of N participants finds the pilot's direction significant.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from app.commands.analyze import POSTHOC_CHOICES, add_gate_option
from app.errors import CommandError

DEFAULT_PARTICIPANTS = "8,16,24,32,48"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "power",
        help="power of the study design by simulation, from a pilot or effect sizes",
        description=(
            "Simulates studies of each size N from a pilot study (a tidy responses CSV or a "
            "study database: its rating distributions per condition and its covariance, ratings "
            "kept ordinal 1-5) or from effect sizes in a TOML file (docs/analysis.md), analyses "
            "each one as 'laughlab analyze' does (RM-ANOVA and the post-hoc method behind Table "
            "1's stars) and reports per item and pair how often the pilot's direction comes out "
            "significant, with Monte-Carlo intervals, and the smallest N (a multiple of 8) "
            "reaching 80%%."
        ),
    )
    parser.add_argument(
        "--pilot", type=Path, required=True, help="pilot .csv / study .db, or effect sizes .toml"
    )
    parser.add_argument(
        "--participants",
        default=DEFAULT_PARTICIPANTS,
        help=f"study sizes N, comma-separated, each >= 4 (default: {DEFAULT_PARTICIPANTS})",
    )
    parser.add_argument(
        "--simulations", default="2000", help="simulated studies per size (default: 2000)"
    )
    parser.add_argument(
        "--posthoc",
        choices=POSTHOC_CHOICES,
        default="tukey-mv",
        help="post-hoc method behind the stars (default: tukey-mv)",
    )
    add_gate_option(parser, default="anova")
    parser.add_argument("--seed", default="2014", help="random seed (default: 2014)")
    parser.add_argument(
        "--workers", help="processes to simulate in (default: one per available core)"
    )
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.add_argument("--out", type=Path, help="folder for power.png and power.csv (created)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    parser.set_defaults(func=run)


def whole_number(text: str, option: str, *, minimum: int) -> int:
    """``text`` as an int ≥ ``minimum``, else a :class:`CommandError` naming ``option``."""
    try:
        value = int(text.strip())
    except ValueError:
        raise CommandError(f"{option}={text!r} must be a whole number") from None
    if value < minimum:
        raise CommandError(f"{option}={value} must be >= {minimum}")
    return value


def participant_sizes(text: str) -> list[int]:
    """``"8,16,24"`` → ``[8, 16, 24]``; each a whole number ≥ 4, none repeated."""
    parts = [part.strip() for part in text.split(",")]
    if not text.strip() or any(not part.isdigit() for part in parts):
        raise CommandError(f"--participants={text!r} must be whole numbers separated by commas")
    sizes = [int(part) for part in parts]
    small = [n for n in sizes if n < 4]
    if small:
        raise CommandError(f"--participants={text!r}: N={small[0]} must be >= 4")
    if len(set(sizes)) != len(sizes):
        raise CommandError(f"--participants={text!r} repeats a size")
    return sizes


def available_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def run(args: argparse.Namespace) -> int:
    sizes = participant_sizes(args.participants)
    simulations = whole_number(args.simulations, "--simulations", minimum=1)
    seed = whole_number(args.seed, "--seed", minimum=0)
    workers = (
        available_cores()
        if args.workers is None
        else whole_number(args.workers, "--workers", minimum=1)
    )
    from tqdm import tqdm

    from analysis.power import CHUNK, simulate_power
    from analysis.power_report import power_text, power_to_json, write_power
    from analysis.power_spec import read_pilot

    models = read_pilot(args.pilot)
    tasks = len(sizes) * -(-simulations // CHUNK)
    with tqdm(
        total=len(sizes) * simulations,
        unit="study",
        desc="power",
        file=sys.stderr,
        disable=args.no_progress,
        dynamic_ncols=True,
    ) as bar:
        analysis = simulate_power(
            models,
            participants=sizes,
            simulations=simulations,
            posthoc=args.posthoc,
            gate=args.gate,
            seed=seed,
            workers=min(workers, tasks),
            progress=bar.update,
        )
    if args.out is not None:
        written = write_power(analysis, args.out)
        print(f"wrote {', '.join(path.name for path in written)} to {args.out}", file=sys.stderr)
    if args.json:
        document = {"pilot": str(args.pilot), **power_to_json(analysis)}
        print(json.dumps(document, allow_nan=False))
    else:
        print(power_text(analysis), end="")
    return 0
