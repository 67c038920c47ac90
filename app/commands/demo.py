"""``laughlab demo``: the main job on the embedded default (what ``make demo`` runs).

With a display, the agent tells a riddle and laughs, then listens to one and laughs at its end,
in the desktop window. Without one (or with ``--headless``), every step runs into ``--out``: the
simulated corpus, a model trained on it, the four conditions' reactions as a video with sound
and a contact sheet, a scripted study of 16 participants through the real session code, and its
analysis (Table 1 and the report). Everything is cached: a second run is quick.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from app.errors import CommandError

DEFAULT_OUT = Path("out/demo")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "demo",
        help="run the main job on the embedded default",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder (cached)")
    parser.add_argument("--headless", action="store_true", help="no window, even with a display")
    parser.add_argument(
        "--participants", type=int, default=16, help="scripted participants (default 16)"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not 1 <= args.participants <= 1000:
        raise CommandError(f"--participants={args.participants} must be in 1..1000")
    if wants_window(args):
        from app.demo.window import run_window_demo

        return run_window_demo(args.out)
    from app.demo.headless import run_headless

    started = time.perf_counter()
    outputs = run_headless(args.out, participants=args.participants)
    elapsed = time.perf_counter() - started
    print(f"laughlab demo finished in {elapsed:.0f} s; open:")
    for label, path in (
        ("report", outputs.report),
        ("table 1", outputs.table1),
        ("video", outputs.video),
        ("images", outputs.sheet),
        ("responses", outputs.responses),
        ("study database", outputs.database),
        ("model", outputs.model),
        ("corpus", outputs.corpus),
    ):
        print(f"  {label:<15} {path}")
    print()
    print(outputs.table1.read_text(encoding="utf-8"))
    return 0


def wants_window(args: argparse.Namespace) -> bool:
    """The demo opens its window when there is a display and ``--headless`` was not given."""
    return not args.headless and bool(os.environ.get("DISPLAY"))
