"""The ``laughlab`` command: one program, a subcommand per job (see DESIGN.md's contract).

Each subcommand lives in its own module under :mod:`app.commands` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to a function taking the parsed
arguments and returning an exit status. Heavy imports happen inside those functions so that
``laughlab --help`` stays instant.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
import warnings
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from typing import TextIO

COMMAND_MODULES = (
    "corpus",
    "train",
    "synth",
    "laugh_audio",
    "evaluate",
    "render",
    "play",
    "orders",
    "check",
    "listen",
    "run",
    "simulate",
    "export",
    "analyze",
    "transcribe",
    "power",
    "demo",
    "bench",
)
"""Modules of :mod:`app.commands`, in the order ``--help`` lists them."""

EXIT_USAGE = 2


def _version() -> str:
    try:
        return version("laughlab")
    except PackageNotFoundError:
        return "unknown"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="laughlab",
        description="Laughter animation synthesis and the riddle experiment (Ding et al., 2014).",
    )
    parser.add_argument("--version", action="version", version=f"laughlab {_version()}")
    parser.add_argument(
        "--debug", action="store_true", help="show full tracebacks instead of one-line errors"
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"app.commands.{name}").register(subparsers)
    return parser


def _show_warning(  # noqa: PLR0917 -- the signature warnings.showwarning requires
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    print(f"laughlab: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``laughlab`` with ``argv``; returns the exit status (0 ok, 2 bad input)."""
    from app.errors import user_error_types

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    if not args.debug:
        warnings.showwarning = _show_warning
    user_errors = user_error_types()
    try:
        status = args.func(args)
    except user_errors as error:
        if args.debug:
            traceback.print_exc()
        print(f"laughlab: error: {_one_line(str(error))}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # The reader went away (`laughlab orders | head`): not an error of ours.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as error:
        if args.debug:
            traceback.print_exc()
        where = f"{error.filename}: " if error.filename else ""
        print(f"laughlab: error: {where}{_one_line(error.strerror or str(error))}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("laughlab: interrupted", file=sys.stderr)
        return 130
    return int(status or 0)


def _one_line(text: str) -> str:
    return " ".join(text.split())


if __name__ == "__main__":
    sys.exit(main())
