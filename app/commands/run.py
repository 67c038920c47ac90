"""``laughlab run --config STUDY.toml --participant ID``: one participant's session in a window.

The experimenter's setup screen comes first (study, participant and their order, sound
devices); then the participant's session, every answer committed at once. Stopped midway or
crashed, the same command resumes at the first unanswered trial.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from app.commands.render import add_render_scale_option, parse_size, render_scale_of
from app.errors import CommandError

if TYPE_CHECKING:
    from experiment.config import StudyConfig


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "run",
        help="run one participant's session in the desktop window",
        description=(
            "Opens the agent's window with the experimenter's setup screen, then runs the "
            "participant's four riddles and questionnaires. Keys during the session: Ctrl+R "
            "react now, Ctrl+K skip the reaction, Esc or Ctrl+Q stop (asks first; answers are "
            "kept), F11 fullscreen. Exit status 0 when the session is complete, 1 when it was "
            "stopped before the end (run the same command again to resume)."
        ),
    )
    parser.add_argument("--config", type=Path, required=True, help="study configuration (.toml)")
    parser.add_argument(
        "--participant", required=True, help="participant ID (letters, digits, - _)"
    )
    parser.add_argument("--db", type=Path, help="study database (default: the study's database)")
    parser.add_argument("--size", default="1280x720", help="window size WxH")
    parser.add_argument("--fullscreen", action="store_true", help="fill the primary monitor")
    add_render_scale_option(parser)
    parser.add_argument(
        "--no-setup", action="store_true", help="skip the setup screen and start at once"
    )
    parser.add_argument(
        "--redo", action="store_true", help="run a finished participant again (answers set aside)"
    )
    parser.add_argument(
        "--cache", type=Path, help="speech cache folder (default: ~/.cache/laughlab/speech)"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from app.commands.simulate import default_cache
    from experiment.check import check_study
    from experiment.config import load_config
    from experiment.plan import check_participant_id

    size = parse_size(args.size)
    render_scale = render_scale_of(args)
    check_participant_id(args.participant)
    config = load_config(args.config)
    database = args.db if args.db is not None else config.database
    if database is None:
        raise CommandError(f"{args.config}: the study names no database; give --db")
    _refuse_early(config, database, args.participant, redo=args.redo)
    check_study(config)  # a bad voice or laugh file fails now, not at the first trial
    _require_display()
    from app.desktop.launch import DesktopOptions, run_desktop  # the window's stack: after

    options = DesktopOptions(
        cache=args.cache or default_cache(),
        size=size,
        fullscreen=args.fullscreen,
        render_scale=render_scale,
        setup=not args.no_setup,
        redo=args.redo,
    )
    result = run_desktop(config, args.participant, database, options)
    if result.outcome == "completed":
        print(f"{result.database}: {result.participant} finished ({result.answers} answers)")
        return 0
    if result.outcome == "cancelled":
        print(f"{result.database}: no session started", file=sys.stderr)
        return 1
    print(
        f"{result.database}: {result.participant} stopped after {result.answers} answers;"
        " run the same command again to resume",
        file=sys.stderr,
    )
    return 1


def _require_display() -> None:
    """No window can open without a display: say so before anything is created."""
    if not sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise CommandError(
            "no display (DISPLAY is not set): laughlab run opens a window; run it in the"
            " desktop session (laughlab simulate runs scripted participants without one)"
        )


def _refuse_early(config: StudyConfig, database: Path, participant: str, *, redo: bool) -> None:
    """Refused before any window opens: a finished participant (unless ``--redo``), one in a
    session elsewhere, or a study whose design changed since the database was started."""
    from experiment.storage import StudyDatabase

    if not database.exists():
        return
    with StudyDatabase(database, study=config.name) as db:
        problem = db.design_problem(config)
        if problem is not None:
            raise CommandError(problem)
        holder = db.held_elsewhere(participant)
        if holder is not None:
            raise CommandError(db.busy_message(holder))
        record = db.participant(participant)
    if record is not None and record.finished and not redo:
        raise CommandError(
            f"{database}: participant {participant!r} has finished the study ({record.number});"
            " give --redo to run them again"
        )
