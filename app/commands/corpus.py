"""``laughlab corpus simulate|info``: build the simulated corpus, or summarise any corpus."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from app.errors import CommandError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "corpus",
        help="simulate a laughter corpus or summarise one",
        description="Laughter corpora in laughlab's format (docs/corpus-format.md).",
    )
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    simulate = actions.add_parser(
        "simulate",
        help="write the simulated laughter corpus",
        description=(
            "Writes a deterministic simulated corpus (docs/simulated-corpus.md): the same seed "
            "gives identical files. Defaults match the paper's head-tracked sub-corpus."
        ),
    )
    simulate.add_argument("--out", type=Path, required=True, help="output folder (new or empty)")
    simulate.add_argument("--seed", type=int, default=None, help="random seed (default 2014)")
    simulate.add_argument("--episodes", type=int, default=None, help="laugh episodes (default 100)")
    simulate.add_argument("--subjects", type=int, default=None, help="subjects (default 4)")
    simulate.set_defaults(func=run_simulate)
    info = actions.add_parser(
        "info",
        help="episodes, subjects, seconds, count per pseudo-phoneme",
        description="Summarises a corpus from its manifest and segmentations.",
    )
    info.add_argument("corpus", type=Path, help="corpus folder")
    info.add_argument("--json", action="store_true", help="print one JSON object")
    info.set_defaults(func=run_info)


def run_simulate(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from synthesis.corpus import simulate

    seed = simulate.DEFAULT_SEED if args.seed is None else args.seed
    episodes = simulate.DEFAULT_EPISODES if args.episodes is None else args.episodes
    subjects = simulate.DEFAULT_SUBJECTS if args.subjects is None else args.subjects
    if not 1 <= episodes <= 100_000:
        raise CommandError(f"--episodes={episodes} must be in 1..100000")
    if not 1 <= subjects <= 1000:
        raise CommandError(f"--subjects={subjects} must be in 1..1000")
    started = time.perf_counter()
    with tqdm(total=episodes, unit="episode", desc="simulating", file=sys.stderr) as bar:
        simulate.simulate_corpus(
            args.out,
            seed=seed,
            episodes=episodes,
            subjects=subjects,
            progress=lambda done, total: bar.update(1),
        )
    elapsed = time.perf_counter() - started
    print(f"wrote {args.out}: {episodes} episodes, {subjects} subjects in {elapsed:.1f} s")
    return 0


def run_info(args: argparse.Namespace) -> int:
    from synthesis.corpus.info import corpus_info

    info = corpus_info(args.corpus)
    if args.json:
        print(json.dumps(info))
    else:
        print(format_info(info))
    return 0


def format_info(info: dict[str, Any]) -> str:
    lines = [
        f"episodes  {info['episodes']}",
        f"subjects  {info['subjects']}",
        f"seconds   {info['seconds']:.1f}",
        "pseudo-phonemes:",
    ]
    total = sum(info["phonemes"].values()) or 1
    for label, count in info["phonemes"].items():
        lines.append(f"  {label:<10} {count:>6}  {100 * count / total:5.1f} %")
    lines.append(f"  {'total':<10} {total:>6}")
    return "\n".join(lines)
