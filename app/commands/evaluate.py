"""``laughlab evaluate --corpus DIR [--json]``: held-out objective scores against baselines."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="held-out objective scores of the models against baselines",
        description=(
            "Leave-one-subject-out evaluation: lip/jaw RMSE and Pearson r of the contextual "
            "Gaussian models against baselines, head/eyebrow selection costs, and on a "
            "simulated corpus the recovery of its hidden parameters."
        ),
    )
    parser.add_argument("--corpus", type=Path, required=True, help="corpus folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def _head_brow_evaluator() -> Callable[[Path], dict[str, Any]] | None:
    try:
        from synthesis.evaluation.headbrow import evaluate_headbrow
    except ImportError:  # the head/brow evaluation is optional
        return None
    return evaluate_headbrow


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from synthesis.corpus import open_corpus
    from synthesis.evaluation import evaluate_lipjaw

    corpus = open_corpus(args.corpus)  # a bad folder fails here, before any progress bar
    # Two passes over the episodes: statistics, then held-out prediction.
    total = 2 * len(corpus.entries)
    with tqdm(total=total, unit="episode", desc="lip/jaw", file=sys.stderr, leave=False) as bar:
        result = evaluate_lipjaw(corpus.root, progress=lambda _: bar.update(1))
    head_brow = _head_brow_evaluator()
    if head_brow is not None:
        result.update(head_brow(corpus.root))
    if args.json:
        print(json.dumps(result, sort_keys=True))
    else:
        print(format_result(result))
    return 0


def _table(title: str, rows: dict[str, dict[str, Any]]) -> list[str]:
    columns = list(dict.fromkeys(key for row in rows.values() for key in row))
    width = max(len(name) for name in rows)
    lines = [title, f"  {'':<{width}}  " + "  ".join(f"{c:>14}" for c in columns)]
    for name, row in rows.items():
        cells = [_cell(row.get(c)) for c in columns]
        lines.append(f"  {name:<{width}}  " + "  ".join(f"{cell:>14}" for cell in cells))
    return lines


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return "-" if value is None else str(value)


def format_result(result: dict[str, Any]) -> str:
    """The evaluation as readable tables (one per part)."""
    lines: list[str] = []
    if "lip_jaw" in result:
        lines += _table("lip/jaw, leave-one-subject-out (RMSE in FAPU)", result["lip_jaw"])
    recovery = result.get("lip_jaw_recovery")
    if recovery:
        lines.append(
            f"lip/jaw parameter recovery: RMSE of the means {recovery['mean_rmse']:.2f} FAPU "
            f"({100 * recovery['relative']:.1f} % of their spread)"
        )
        per_phoneme = {
            label: {"frames": item["frames"], "mean_rmse": item["rmse"]}
            for label, item in recovery["phonemes"].items()
        }
        lines += _table("  per phoneme", per_phoneme)
    if "head_brow" in result:
        lines += _table("head/eyebrows, leave-one-subject-out", result["head_brow"])
    for key, value in result.items():
        if key not in ("lip_jaw", "lip_jaw_recovery", "head_brow"):
            lines.append(f"{key}: {json.dumps(value, sort_keys=True)}")
    return "\n".join(lines)
