"""``laughlab simulate --config STUDY.toml --participants N --db STUDY.db [--seed S] [--realtime]``.

Scripted participants through the real session code, headless (see :mod:`experiment.simulate`).
Re-running after an interruption resumes: finished participants are skipped, an interrupted one
continues at its first unanswered trial.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

from app.errors import CommandError
from experiment.ids import shown as shown_value

MAX_SEED = 2**63 - 1
"""Seeds are non-negative 64-bit integers (numpy's seed sequences take no negative number)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate",
        help="run scripted participants through the session, headless",
        description=(
            "Runs participants sim-001 .. sim-N through the real session state machine and "
            "listener: espeak-ng voices tell the riddles, answers come from a response model "
            "with condition effects and are committed one by one to the study database."
        ),
    )
    parser.add_argument("--config", type=Path, required=True, help="study configuration (.toml)")
    parser.add_argument("--participants", type=int, required=True, help="how many participants")
    parser.add_argument("--db", type=Path, required=True, help="study database (created if new)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random draw")
    parser.add_argument(
        "--realtime", action="store_true", help="take as long as real sessions (audio at 1x)"
    )
    parser.add_argument(
        "--cache", type=Path, help="speech cache folder (default: ~/.cache/laughlab/speech)"
    )
    parser.set_defaults(func=run)


def cache_root() -> Path:
    """laughlab's cache folder: ``$XDG_CACHE_HOME/laughlab``, else ``~/.cache/laughlab``."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "laughlab"


def default_cache() -> Path:
    """``$XDG_CACHE_HOME/laughlab/speech``, else ``~/.cache/laughlab/speech``."""
    return cache_root() / "speech"


def run(args: argparse.Namespace) -> int:
    from experiment.check import check_study
    from experiment.config import load_config
    from experiment.simulate import SessionSummary, simulate_study
    from experiment.speech import SpeechCache
    from experiment.storage import StudyDatabase

    if not 1 <= args.participants <= 10000:
        raise CommandError(f"--participants must be from 1 to 10000 ({args.participants})")
    if not 0 <= args.seed <= MAX_SEED:
        raise CommandError(f"--seed must be from 0 to {MAX_SEED} ({shown_value(args.seed)})")
    config = load_config(args.config)
    check_study(config, simulation=True)  # a bad voice or laugh file fails now, not mid-study
    latencies: list[float] = []

    def progress(summary: SessionSummary) -> None:
        latencies.extend(summary.latencies)
        resumed = (
            f", resumed at trial {summary.start_position}" if summary.start_position > 1 else ""
        )
        print(f"{summary.participant}: {summary.answers} answers{resumed}", file=sys.stderr)

    with StudyDatabase(args.db, study=config.name) as db:
        simulate_study(
            config,
            db,
            args.participants,
            cache=SpeechCache(args.cache or default_cache()),
            seed=args.seed,
            realtime=args.realtime,
            progress=progress,
        )
        total = db.answer_count()
    shown = ""
    if latencies:
        shown = f"; trigger latency median {1000 * statistics.median(latencies):.0f} ms"
    print(f"{args.db}: {total} answers{shown}")
    return 0
