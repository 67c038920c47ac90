"""``laughlab orders [--config C] [--participants N] [--json]``: the counterbalanced orders."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from app.errors import CommandError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "orders",
        help="print the counterbalanced condition orders",
        description=(
            "Prints the condition order (and riddles) of participants 1..N: the 8 alternating "
            "orders by default, participant p getting order ((p - 1) mod 8) + 1, or the orders "
            "of a study configuration; then how well they balance positions and transitions."
        ),
    )
    parser.add_argument("--config", type=Path, help="study configuration (.toml)")
    parser.add_argument("--participants", type=int, help="how many participants (default: 8)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from experiment.orders import balance

    count = 8 if args.participants is None else args.participants
    if not 1 <= count <= 100000:
        raise CommandError(f"--participants must be from 1 to 100000 ({count})")
    rows, assigned = _planned(args.config, count)
    report = balance([row["conditions"] for row in rows])
    summary: dict[str, Any] = {
        "positions": {code: list(counts) for code, counts in report.positions.items()},
        "transitions": report.transitions,
        "first_speaking": report.first_speaking,
        "problems": report.problems(),
    }
    if args.json:
        output: dict[str, Any] = {"participants": rows, "balance": summary}
        if assigned:
            output["assigned"] = assigned
        print(json.dumps(output, ensure_ascii=False))
    else:
        _print_table(rows, assigned, summary)
    return 0


def _planned(
    config_path: Path | None, count: int
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """One row per participant number, and the participants the configuration assigns by name."""
    from experiment.orders import ALTERNATING_ORDERS, order_number_for

    if config_path is None:
        rows = []
        for number in range(1, count + 1):
            order = order_number_for(number, len(ALTERNATING_ORDERS))
            conditions = list(ALTERNATING_ORDERS[order - 1])
            rows.append({"participant": number, "order": order, "conditions": conditions})
        return rows, []
    from experiment.check import check_study
    from experiment.config import load_config
    from experiment.plan import make_plan

    config = load_config(config_path)
    check_study(config)  # a bad voice or laugh file fails here, not mid-session
    rows = []
    for number in range(1, count + 1):
        plan = make_plan(config, f"p{number}", number)
        rows.append(
            {
                "participant": number,
                "order": plan.order,
                "conditions": list(plan.conditions),
                "riddles": [trial.riddle.id for trial in plan.trials],
            }
        )
    assigned = [
        {"participant": name, "conditions": list(order)}
        for name, order in config.orders.assignment.items()
    ]
    return rows, assigned


def _print_table(
    rows: list[dict[str, Any]], assigned: list[dict[str, Any]], summary: dict[str, Any]
) -> None:
    print("participant  order  conditions")
    for row in rows:
        riddles = f"   riddles {', '.join(row['riddles'])}" if "riddles" in row else ""
        conditions = " ".join(row["conditions"])
        print(f"{row['participant']:>11}  {row['order']:>5}  {conditions}{riddles}")
    for row in assigned:
        print(f"{row['participant']:>11}  (set)  {' '.join(row['conditions'])}")
    print("\nposition counts (1..4):")
    for code, counts in summary["positions"].items():
        print(f"  {code}: {' '.join(str(c) for c in counts)}")
    print("transitions: " + ", ".join(f"{k} {v}" for k, v in summary["transitions"].items()))
    print(f"start by speaking: {summary['first_speaking']} of {len(rows)}")
    problems = summary["problems"]
    print("balance: " + ("; ".join(problems) if problems else "balanced"))
