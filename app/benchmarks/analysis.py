"""``analysis_10k_s``: the full analysis of 10,000 participants × 9 items × 4 conditions;
``analysis_mixed_s``: both mixed models of every item of a 48-participant study."""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np
import pandas as pd

PARTICIPANTS = 10_000
SEED = 20140505


def simulated_responses(
    participants: int = PARTICIPANTS, *, seed: int = SEED, riddles: int = 0
) -> pd.DataFrame:
    """A tidy responses table with small condition effects and participant offsets.

    With ``riddles`` > 0 each participant hears that many riddles' first four, tied to the
    conditions as the session's ``rotate`` scheme does over the eight alternating orders, each
    riddle shifts every item's ratings by its own amount, and the table has a ``riddle`` column.
    """
    from analysis import CONDITIONS, ITEMS

    rng = np.random.default_rng(seed)
    k, m = len(CONDITIONS), len(ITEMS)
    ids = np.array([f"P{p + 1:05d}" for p in range(participants)])
    effects = rng.normal(0.0, 0.3, size=(1, k, m))
    latent = 3.0 + rng.normal(0.0, 0.7, size=(participants, 1, 1)) + effects
    latent = latent + rng.normal(0.0, 0.8, size=(participants, k, m))
    columns: dict[str, np.ndarray] = {}
    if riddles:
        told = riddle_assignment(participants, riddles)
        latent = latent + rng.normal(0.0, 0.3, size=(riddles, m))[told]
        columns["riddle"] = np.repeat(np.char.add("riddle", (told + 1).astype(str)).ravel(), m)
    return pd.DataFrame(
        {
            "participant": np.repeat(ids, k * m),
            "condition": np.tile(np.repeat(CONDITIONS, m), participants),
            "item": np.tile(ITEMS, participants * k),
            "rating": np.clip(np.rint(latent), 1, 5).astype(int).ravel(),
            **columns,
        }
    )


def riddle_assignment(participants: int, riddles: int) -> np.ndarray:
    """Riddle index per participant and condition (``CONDITIONS`` order), shape (P, 4)."""
    from experiment.design import CONDITIONS
    from experiment.orders import ALTERNATING_ORDERS, riddle_indices_for

    told = np.zeros((participants, len(CONDITIONS)), dtype=int)
    for p in range(participants):
        order = ALTERNATING_ORDERS[p % len(ALTERNATING_ORDERS)]
        for condition, riddle in zip(order, riddle_indices_for(p + 1, order, riddles), strict=True):
            told[p, CONDITIONS.index(condition)] = riddle
    return told


def full_analysis(responses: pd.DataFrame) -> None:
    """Validation, every item's tests (all post-hoc methods and Wilcoxon) and Table 1."""
    from analysis import analyze, to_markdown, validate_responses

    study = analyze(validate_responses(responses))
    to_markdown(study.table1)


def run(quick: bool) -> dict[str, Any]:
    responses = simulated_responses()
    full_analysis(responses.head(36 * 50))  # imports and first-call caches out of the timing
    times = []
    for _ in range(1 if quick else 3):
        started = time.perf_counter()
        full_analysis(responses)
        times.append(time.perf_counter() - started)
    return {
        "analysis_10k_s": statistics.median(times),
        "analysis_mixed_s": mixed_seconds(quick),
        "power_s": power_seconds(quick),
        "repetitions": {
            key: len(times) for key in ("analysis_10k_s", "analysis_mixed_s", "power_s")
        },
    }


MIXED_PARTICIPANTS = 48
MIXED_RIDDLES = 4


def mixed_analysis(responses: pd.DataFrame) -> None:
    """The linear and the cumulative link mixed model of every item."""
    from analysis.mixed_fit import mixed_models

    for _, rows in responses.groupby("item", sort=False):
        mixed_models(rows)


def mixed_seconds(quick: bool) -> float:
    """``analysis_mixed_s``: :func:`mixed_analysis` of 48 participants × 9 items, 4 riddles."""
    responses = simulated_responses(MIXED_PARTICIPANTS, riddles=MIXED_RIDDLES)
    mixed_analysis(responses[responses["item"] == "warm"])  # imports out of the timing
    times = []
    for _ in range(1 if quick else 3):
        started = time.perf_counter()
        mixed_analysis(responses)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def power_seconds(quick: bool) -> float:
    """``power_s``: ``laughlab power``'s work on a 16-participant pilot, 2000 studies × 5 sizes.

    Fitting the models, the studentized range tables and the simulations over every core,
    process start included; median of three runs (one when quick).
    """
    from analysis.batch import tukey_survival
    from analysis.power import simulate_power
    from analysis.power_model import pilot_models
    from app.commands.power import available_cores

    times = []
    for _ in range(1 if quick else 3):
        tukey_survival.cache_clear()
        started = time.perf_counter()
        models = pilot_models(simulated_responses(16))
        simulate_power(models, simulations=2000, workers=available_cores())
        times.append(time.perf_counter() - started)
    return statistics.median(times)
