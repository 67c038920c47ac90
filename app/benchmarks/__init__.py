"""Benchmarks behind ``laughlab bench``: one module per area, each with ``run(quick) -> dict``.

Each module returns a flat mapping of benchmark key → number (medians unless the key says
otherwise). Keys are fixed by the issues that define them (``analysis_10k_s``, ``vad_frame_us``,
...); see ``laughlab bench --help``. Two entries are not figures: ``"repetitions"`` (key → how
many measurements its figure summarises) and, optionally, ``"machine"`` (fields added to the
machine description). :mod:`app.benchmarks.reference` adds the reference workloads and the
``<key>_per_ref`` ratios.
"""

from __future__ import annotations

BENCHMARK_MODULES = (
    "corpus",
    "synthesis",
    "transcription",
    "render",
    "experiment",
    "analysis",
    "desktop",
)
"""Modules of :mod:`app.benchmarks`, run in this order."""
