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

from app.benchmarks import BENCHMARK_MODULES, reference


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
    """The machine the figures were measured on (``load_*`` and ``gl_renderer`` added by
    :func:`run`)."""
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "cpu_model": reference.cpu_model(),
        "cores": reference.usable_cores(),
    }


def measure(areas: list[str], quick: bool) -> tuple[dict[str, Any], dict[str, Any]]:
    """The machine description and the figures of ``areas``: each module's keys, the reference
    workloads (the CPU one half before and half after the areas), ``<key>_per_ref`` and a
    ``repetitions`` object (key → how many measurements its figure summarises)."""
    description = {**machine(), "load_before": reference.load_average()}
    results: dict[str, Any] = {}
    repetitions: dict[str, int] = {}
    half = 3 if quick else 5
    cpu_times = reference.cpu_reference_times(half)
    for area in areas:
        module = importlib.import_module(f"app.benchmarks.{area}")
        started = time.perf_counter()
        print(f"bench: {area} ...", file=sys.stderr, flush=True)
        figures = dict(module.run(quick=quick))
        description.update(figures.pop("machine", {}))
        repetitions.update(figures.pop("repetitions", {}))
        results.update(figures)
        print(f"bench: {area} done in {time.perf_counter() - started:.1f} s", file=sys.stderr)
    cpu_times += reference.cpu_reference_times(half)
    results[reference.CPU_REFERENCE] = reference.median(cpu_times)
    repetitions[reference.CPU_REFERENCE] = len(cpu_times)
    gl_needed = any(reference.reference_of(key) == reference.GL_REFERENCE for key in results)
    if "gl_renderer" not in description or (gl_needed and reference.GL_REFERENCE not in results):
        name, fills = reference.standalone_gl(half if gl_needed else 0)
        description.setdefault("gl_renderer", name)
        if gl_needed and fills:
            results[reference.GL_REFERENCE] = reference.median(fills)
            repetitions[reference.GL_REFERENCE] = len(fills)
    description["load_after"] = reference.load_average()
    results.update(reference.add_per_ref(results))
    results["repetitions"] = repetitions
    return description, results


def run(args: argparse.Namespace) -> int:
    description, results = measure(args.only or list(BENCHMARK_MODULES), args.quick)
    if args.json:
        print(json.dumps({"machine": description, **results}, sort_keys=True))
        return 0
    repetitions = results.pop("repetitions")
    width = max((len(k) for k in results), default=10)
    print(
        f"{'machine':<{width}}  {description['cpu_model']}, {description['cores']} cores,"
        f" GL {description['gl_renderer']}, load {description['load_before'][0]}"
        f" before / {description['load_after'][0]} after"
    )
    for key, value in description.items():
        print(f"{key:<{width}}  {value}")
    for name in reference.REFERENCES:
        if name in results:
            shown = f"{results[name]:.4g} ms (n={repetitions.get(name, '?')})"
            print(f"{'reference ' + name:<{width}}  {shown}")
    for key in sorted(set(results) - set(reference.REFERENCES)):
        value = results[key]
        shown = f"{value:.4g}" if isinstance(value, float) else str(value)
        if key in repetitions:
            shown += f"  (n={repetitions[key]})"
        print(f"{key:<{width}}  {shown}")
    return 0
