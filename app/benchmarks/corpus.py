"""``corpus_build_s`` and ``train_s``: simulating the default corpus and training on it.

``corpus_build_s`` is the median time of ``simulate_corpus`` with its defaults (100 episodes,
4 subjects, seed 2014: voicing, Praat analysis and motion of every episode); ``train_s`` the
median time of ``train_model`` on that corpus (reading every episode, Praat prosody of its audio,
lip/jaw statistics and fit, head/eyebrow segment library). Goal: ``train_s`` ≤ 10 s.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path
from typing import Any


def run(quick: bool) -> dict[str, Any]:
    from synthesis.bundle import train_model
    from synthesis.corpus import simulate_corpus

    repeats = 1 if quick else 3
    build, train = [], []
    with tempfile.TemporaryDirectory(prefix="laughlab-bench-") as folder:
        for repeat in range(repeats):
            started = time.perf_counter()
            corpus = simulate_corpus(Path(folder) / f"default-{repeat}")
            build.append(time.perf_counter() - started)
        for _ in range(repeats):
            started = time.perf_counter()
            train_model(corpus)
            train.append(time.perf_counter() - started)
    return {
        "corpus_build_s": statistics.median(build),
        "train_s": statistics.median(train),
        "repetitions": {"corpus_build_s": len(build), "train_s": len(train)},
    }
