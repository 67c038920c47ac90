"""``laughlab analyze DATA --out DIR [--posthoc METHOD] [--gate G] [--mixed] [--json]``: Table 1."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from analysis import StudyAnalysis

POSTHOC_CHOICES = ("tukey-mv", "tukey-pooled", "holm", "tukey-independent")
"""The post-hoc methods of :mod:`analysis` (repeated here so that ``--help`` stays instant)."""

GATE_CHOICES = ("none", "anova")
""":data:`analysis.design.POSTHOC_GATES`, repeated for the same reason."""


def add_gate_option(parser: argparse.ArgumentParser, *, default: str) -> None:
    """``--gate none|anova``: whether a pair's star needs its item's ANOVA to be significant."""
    parser.add_argument(
        "--gate",
        choices=GATE_CHOICES,
        default=default,
        help="'anova': stars only in items whose repeated-measures ANOVA is significant "
        "(Greenhouse-Geisser p < .05), as in the paper; this holds the familywise "
        f"false-positive rate at 5%% for every method; 'none': every item (default: {default})",
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "analyze",
        help="Table 1 and the full report from a study DB or tidy CSV",
        description=(
            "Analyses a study's responses (a tidy responses CSV, or a study SQLite database "
            "with a 'responses' table or view): per item a repeated-measures ANOVA with "
            "sphericity test and Greenhouse-Geisser correction, the role x expression ANOVA, "
            "Friedman's test, post-hoc comparisons of the condition pairs and Wilcoxon "
            "signed-rank checks, effect sizes (generalized eta squared, Cohen's d_z with 95% "
            "intervals). Writes report.html, table1.{md,tex,html,csv}, anova.csv, posthoc.csv, "
            "effects.csv and the plots into --out; with --mixed also mixed.csv and "
            "mixed_contrasts.csv."
        ),
    )
    parser.add_argument("data", type=Path, help="tidy responses .csv or study .db")
    parser.add_argument("--out", type=Path, required=True, help="output folder (created)")
    parser.add_argument(
        "--posthoc",
        choices=POSTHOC_CHOICES,
        default="tukey-mv",
        help="post-hoc method behind Table 1's stars (default: tukey-mv)",
    )
    add_gate_option(parser, default="none")
    parser.add_argument(
        "--columns",
        help="Table 1's items, comma-separated (default: agent_liking,stiff,warm,boring,"
        "amusing,cold)",
    )
    parser.add_argument(
        "--mixed",
        action="store_true",
        help="also fit per item the linear mixed model (lme4/lmerTest) and the cumulative link "
        "mixed model (ordinal::clmm) with participants and riddles as random effects; the data "
        "need a 'riddle' column",
    )
    parser.add_argument("--json", action="store_true", help="print the results as one JSON object")
    parser.set_defaults(func=run)


def quiet_matplotlib() -> None:
    """No window backend, and matplotlib's font cache in laughlab's own cache folder."""
    from app.commands.simulate import cache_root

    os.environ.setdefault("MPLBACKEND", "Agg")
    if "MPLCONFIGDIR" not in os.environ:
        folder = cache_root() / "matplotlib"
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        os.environ["MPLCONFIGDIR"] = str(folder)


def write_private(study: StudyAnalysis, out: Path, source: str) -> list[Path]:
    """The report's files, readable by their owner only (they hold participant data)."""
    from analysis import write_report

    created = not out.exists()
    previous = os.umask(0o077)
    try:
        written = write_report(study, out, source=source)
    finally:
        os.umask(previous)
    for path in written:
        Path(path).chmod(0o600)  # files that were already there keep no wider mode
    if created:
        out.chmod(0o700)
    return written


def run(args: argparse.Namespace) -> int:
    quiet_matplotlib()
    from analysis import analyze, read_responses, to_json_dict, to_markdown

    responses = read_responses(args.data)
    columns = None
    if args.columns is not None:
        columns = [name.strip() for name in args.columns.split(",") if name.strip()]
    if args.mixed:
        from analysis.mixed import require_stimulus

        require_stimulus(responses, source=str(args.data))
    study = analyze(
        responses, posthoc=args.posthoc, columns=columns, mixed=args.mixed, gate=args.gate
    )
    written = write_private(study, args.out, source=args.data.name)
    if args.json:
        print(json.dumps(to_json_dict(study), allow_nan=False))
        return 0
    print(to_markdown(study.table1), end="")
    gated = ", only in items with a significant ANOVA" if study.table1.gate == "anova" else ""
    print(
        f"stars: {study.posthoc_method}{gated}; "
        f"{len(study.exclusions)} participant-item exclusion(s)"
    )
    print(f"wrote {len(written)} files to {args.out}", file=sys.stderr)
    return 0
