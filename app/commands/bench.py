"""``laughlab bench [--json] [--only AREA] [--quick]``: the performance figures of this machine."""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import sys
import time
from typing import Any

from app.benchmarks import BENCHMARK_MODULES


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bench",
        help="run the benchmarks and print their figures",
        description="Runs every benchmark (medians over repeats) and prints a table or JSON.",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--only", action="append", choices=BENCHMARK_MODULES, help="run only this area (repeatable)"
    )
    parser.add_argument("--quick", action="store_true", help="fewer repeats (rougher figures)")
    parser.set_defaults(func=run)


def machine() -> dict[str, Any]:
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
    }


def run(args: argparse.Namespace) -> int:
    areas = args.only or list(BENCHMARK_MODULES)
    results: dict[str, Any] = {}
    for area in areas:
        module = importlib.import_module(f"app.benchmarks.{area}")
        started = time.perf_counter()
        print(f"bench: {area} ...", file=sys.stderr, flush=True)
        results.update(module.run(quick=args.quick))
        print(f"bench: {area} done in {time.perf_counter() - started:.1f} s", file=sys.stderr)
    if args.json:
        print(json.dumps({"machine": machine(), **results}, sort_keys=True))
    else:
        width = max((len(k) for k in results), default=10)
        for key, value in machine().items():
            print(f"{key:<{width}}  {value}")
        for key in sorted(results):
            value = results[key]
            shown = f"{value:.4g}" if isinstance(value, float) else str(value)
            print(f"{key:<{width}}  {shown}")
    return 0
