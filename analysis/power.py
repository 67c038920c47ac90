"""Power of the study design by simulation: how often each Table 1 cell comes out significant.

For each number of participants N, :func:`simulate_power` draws studies from each item's
:class:`analysis.power_model.RatingModel` (a pilot's rating distributions and covariance, or
effect sizes), analyses every simulated study as the real analysis does — the one-way RM-ANOVA
and the post-hoc method behind Table 1's stars, computed for the whole batch at once by
:mod:`analysis.batch` — and counts per item and pair the studies in which the pair is significant
in the model's direction (Table 1 would show that condition with a star), in the other
direction, the studies with any significant pair (the familywise rate: under no effect, the
familywise false-positive rate), and those with a significant ANOVA (Greenhouse–Geisser p).

Simulations are split into chunks of :data:`CHUNK` studies, each with its own random stream
(``SeedSequence(seed, spawn_key=(N, chunk, item))``), so the counts are the same for a seed
whatever the number of worker processes, and a size or item does not depend on the others.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from scipy import stats

from analysis.batch import TukeySurvival, batch_posthoc, batch_rm_anova, posthoc_df, tukey_survival
from analysis.cases import MIN_PARTICIPANTS
from analysis.design import (
    CONDITIONS,
    ITEMS,
    PAIRS,
    POSTHOC_GATES,
    POSTHOC_METHODS,
    PosthocGate,
    PosthocMethod,
)
from analysis.errors import AnalysisError
from analysis.power_model import RatingModel

SIGNIFICANCE = 0.05
"""Adjusted p below which Table 1 shows a star (:func:`analysis.posthoc.stars`)."""

TARGET_POWER = 0.80
"""The power the smallest sufficient N is sought for."""

ORDERS = 8
"""The counterbalanced condition orders: a study's N is a multiple of this."""

CHUNK = 250
"""Simulated studies per task and random stream."""

DEFAULT_SEED = 2014

_PAIR_INDEX = np.array([[CONDITIONS.index(a), CONDITIONS.index(b)] for a, b in PAIRS])
_Result = TypeVar("_Result")
_EQUAL = 1e-9
"""Condition means closer than this count as equal: the pair has no direction."""


@dataclass(frozen=True, slots=True)
class PairPower:
    """One pair of one item across the sizes.

    Attributes
    ----------
    pair : str
        ``"SL-SS"`` etc., Table 1's row.
    difference : float
        The model's mean(a) − mean(b).
    direction : str or None
        The condition with the higher model mean; None when the means are equal, and then
        ``hits`` counts significance in either direction.
    hits, opposite : np.ndarray [shape=(sizes,)]
        Simulated studies in which the pair is significant in ``direction`` (in the other one).
    """

    pair: str
    difference: float
    direction: str | None
    hits: np.ndarray
    opposite: np.ndarray


@dataclass(frozen=True, slots=True)
class ItemPower:
    """One item across the sizes: its model means, its pairs, the familywise and ANOVA counts."""

    item: str
    means: dict[str, float]
    pairs: tuple[PairPower, ...]
    familywise: np.ndarray
    anova: np.ndarray


@dataclass(frozen=True, slots=True)
class PowerAnalysis:
    """The result of :func:`simulate_power`: counts out of ``simulations`` per size."""

    participants: tuple[int, ...]
    simulations: int
    posthoc_method: PosthocMethod
    seed: int
    items: dict[str, ItemPower]
    gate: PosthocGate = "anova"

    def rate(self, counts: np.ndarray) -> np.ndarray:
        """Counts as proportions of the simulations."""
        return np.asarray(counts, dtype=float) / self.simulations

    def interval(self, counts: np.ndarray, confidence: float = 0.95) -> np.ndarray:
        """Clopper–Pearson intervals of the proportions, shape ``(sizes, 2)``."""
        return clopper_pearson(counts, self.simulations, confidence=confidence)

    def smallest_n(self, item: str, pair: str, target: float = TARGET_POWER) -> int | None:
        """The smallest simulated N, a multiple of 8, whose power reaches ``target``."""
        found = next(p for p in self.items[item].pairs if p.pair == pair)
        if found.direction is None:
            return None
        return smallest_participants(self.participants, self.rate(found.hits), target=target)


@dataclass(frozen=True, slots=True)
class _Chunk:
    """One task: ``count`` studies of ``participants`` for every model, from chunk ``index``."""

    models: tuple[RatingModel, ...]
    participants: int
    index: int
    count: int
    method: PosthocMethod
    seed: int
    tukey: TukeySurvival | None
    gate: PosthocGate


def clopper_pearson(
    successes: np.ndarray | int, trials: int, *, confidence: float = 0.95
) -> np.ndarray:
    """Exact binomial (Clopper–Pearson) intervals, shape ``(..., 2)``."""
    successes = np.asarray(successes, dtype=float)
    tail = (1.0 - confidence) / 2.0
    with np.errstate(invalid="ignore"):
        low = stats.beta.ppf(tail, successes, trials - successes + 1)
        high = stats.beta.isf(tail, successes + 1, trials - successes)
    low = np.where(successes == 0, 0.0, low)
    high = np.where(successes == trials, 1.0, high)
    return np.stack([low, high], axis=-1)


def smallest_participants(
    participants: Sequence[int], power: np.ndarray, *, target: float = TARGET_POWER
) -> int | None:
    """The smallest N among ``participants`` that is a multiple of 8 with ``power >= target``."""
    eligible = [
        n
        for n, value in zip(participants, power, strict=True)
        if n % ORDERS == 0 and value >= target
    ]
    return min(eligible, default=None)


def check_options(
    participants: Sequence[int], simulations: int, posthoc: str, gate: str = "anova"
) -> None:
    """Raise :class:`AnalysisError` for sizes below 4, no simulations, an unknown method or
    gate."""
    if not participants:
        raise AnalysisError("participants: give at least one study size")
    small = [n for n in participants if n < MIN_PARTICIPANTS]
    if small:
        raise AnalysisError(f"participants={small[0]} must be >= {MIN_PARTICIPANTS}")
    if len(set(participants)) != len(participants):
        raise AnalysisError(f"participants={list(participants)} repeat a size")
    if simulations < 1:
        raise AnalysisError(f"simulations={simulations} must be >= 1")
    if posthoc not in POSTHOC_METHODS:
        raise AnalysisError(
            f"posthoc method {posthoc!r} is not one of {', '.join(POSTHOC_METHODS)}"
        )
    if gate not in POSTHOC_GATES:
        raise AnalysisError(f"posthoc gate {gate!r} is not one of {', '.join(POSTHOC_GATES)}")


def simulate_power(
    models: Mapping[str, RatingModel],
    *,
    participants: Sequence[int] = (8, 16, 24, 32, 48),
    simulations: int = 2000,
    posthoc: PosthocMethod = "tukey-mv",
    gate: PosthocGate = "anova",
    seed: int = DEFAULT_SEED,
    workers: int = 1,
    progress: Callable[[int], None] | None = None,
) -> PowerAnalysis:
    """Simulate ``simulations`` studies per size and analyse each as the real analysis does.

    Parameters
    ----------
    models : mapping of str to RatingModel
        Item → its model (:func:`analysis.power_model.pilot_models`, or effect sizes read by
        :func:`analysis.power_spec.read_effect_sizes`).
    participants : sequence of int
        Study sizes N (each ≥ 4), in the order the results keep.
    simulations : int
        Simulated studies per size.
    posthoc : {"tukey-mv", "tukey-pooled", "holm", "tukey-independent"}
        The post-hoc method whose adjusted p makes Table 1's stars.
    gate : {"anova", "none"}
        ``"anova"`` (the default, the paper's procedure): a pair counts as significant only in
        studies whose RM-ANOVA is significant (Greenhouse–Geisser p < .05), which holds the
        familywise false-positive rate at or below 5 % for every method; ``"none"``: the stars
        of ``laughlab analyze`` without ``--gate`` (with few participants ``tukey-mv`` then
        exceeds 5 %; docs/analysis.md).
    seed : int
        The random seed; the counts depend on it and on nothing else.
    workers : int
        Processes to spread the chunks over (1: this process). More than one are started by
        ``spawn``, which imports the caller's main module again: call this from a script under
        ``if __name__ == "__main__":``.
    progress : callable, optional
        Called with the number of studies just finished, after each chunk.
    """
    participants = tuple(int(n) for n in participants)
    check_options(participants, simulations, posthoc, gate)
    if not models:
        raise AnalysisError("no items to simulate")
    if workers < 1:
        raise AnalysisError(f"workers={workers} must be >= 1")
    ordered = tuple(sorted(models.values(), key=lambda model: _item_number(model.item)))
    with _executor(workers) as executor:
        tukey = _tukey_tables(executor, posthoc, participants)
        tasks = [
            _Chunk(
                ordered, n, index, min(CHUNK, simulations - start), posthoc, seed, tukey[n], gate
            )
            for n in participants
            for index, start in enumerate(range(0, simulations, CHUNK))
        ]
        counts = {
            n: np.zeros((len(ordered), 2 + 2 * len(PAIRS)), dtype=np.int64) for n in participants
        }
        for task, result in _map(executor, _run_chunk, tasks):
            counts[task.participants] += result
            if progress is not None:
                progress(task.count)
    items = {
        model.item: _item_power(model, np.stack([counts[n][row] for n in participants], axis=1))
        for row, model in enumerate(ordered)
    }
    return PowerAnalysis(participants, simulations, posthoc, seed, items, gate)


def _item_number(item: str) -> int:
    if item not in ITEMS:
        raise AnalysisError(f"item {item!r} is not one of {', '.join(ITEMS)}")
    return ITEMS.index(item)


def _executor(workers: int) -> concurrent.futures.Executor:
    if workers == 1:
        return _InlineExecutor()
    # spawn, not fork: the caller may hold threads (BLAS, a GUI) that a fork would copy mid-state
    context = multiprocessing.get_context("spawn")
    return concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context)


class _InlineExecutor(concurrent.futures.Executor):
    """Runs each submitted call at once in this process (no pool to start for one worker)."""

    def submit(
        self, fn: Callable[..., _Result], /, *args: object, **kwargs: object
    ) -> concurrent.futures.Future[_Result]:
        future: concurrent.futures.Future[_Result] = concurrent.futures.Future()
        future.set_result(fn(*args, **kwargs))
        return future


def _map(
    executor: concurrent.futures.Executor,
    function: Callable[[_Chunk], np.ndarray],
    tasks: Sequence[_Chunk],
) -> Iterator[tuple[_Chunk, np.ndarray]]:
    """Yield ``(task, function(task))`` as they finish (in order, one by one, inline)."""
    if isinstance(executor, _InlineExecutor):
        for task in tasks:
            yield task, function(task)
        return
    futures = {executor.submit(function, task): task for task in tasks}
    for future in concurrent.futures.as_completed(futures):
        yield futures[future], future.result()


def _tukey_tables(
    executor: concurrent.futures.Executor, method: PosthocMethod, participants: Sequence[int]
) -> dict[int, TukeySurvival | None]:
    if method == "holm":
        return dict.fromkeys(participants)
    dfs = sorted({posthoc_df(method, n) for n in participants})
    tables = dict(zip(dfs, executor.map(tukey_survival, dfs), strict=True))
    return {n: tables[posthoc_df(method, n)] for n in participants}


def _run_chunk(task: _Chunk) -> np.ndarray:
    """Per model: [familywise, anova, hits of a per pair..., hits of b per pair...]."""
    counts = np.zeros((len(task.models), 2 + 2 * len(PAIRS)), dtype=np.int64)
    for row, model in enumerate(task.models):
        key = (task.participants, task.index, _item_number(model.item))
        rng = np.random.default_rng(np.random.SeedSequence(task.seed, spawn_key=key))
        ratings = model.simulate(task.participants, task.count, rng)
        posthoc = batch_posthoc(ratings, task.method, tukey=task.tukey)
        anova = batch_rm_anova(ratings).p_gg < SIGNIFICANCE
        significant = posthoc.p_adj < SIGNIFICANCE
        if task.gate == "anova":
            significant &= anova[:, np.newaxis]
        counts[row, 0] = np.count_nonzero(significant.any(axis=1))
        counts[row, 1] = np.count_nonzero(anova)
        counts[row, 2 : 2 + len(PAIRS)] = np.sum(significant & (posthoc.diff > 0), axis=0)
        counts[row, 2 + len(PAIRS) :] = np.sum(significant & (posthoc.diff < 0), axis=0)
    return counts


def _item_power(model: RatingModel, counts: np.ndarray) -> ItemPower:
    """Item result from its counts, shape ``(2 + 12, sizes)``."""
    means = model.means
    pairs = []
    for index, (a, b) in enumerate(PAIRS):
        higher_a, higher_b = counts[2 + index], counts[2 + len(PAIRS) + index]
        difference = float(means[_PAIR_INDEX[index, 0]] - means[_PAIR_INDEX[index, 1]])
        if abs(difference) <= _EQUAL:
            pairs.append(PairPower(f"{a}-{b}", 0.0, None, higher_a + higher_b, 0 * higher_a))
        elif difference > 0:
            pairs.append(PairPower(f"{a}-{b}", difference, a, higher_a, higher_b))
        else:
            pairs.append(PairPower(f"{a}-{b}", difference, b, higher_b, higher_a))
    return ItemPower(
        item=model.item,
        means=dict(zip(CONDITIONS, (float(m) for m in means), strict=True)),
        pairs=tuple(pairs),
        familywise=counts[0],
        anova=counts[1],
    )
