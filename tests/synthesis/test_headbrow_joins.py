"""The exact Viterbi on prepared join tables: the same choices as brute force and as the
matrix-product Viterbi it replaced (kept in ``viterbi_reference.py``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from viterbi_reference import reference_viterbi

from synthesis.bundle import default_model
from synthesis.corpus.grammar import CallSampler, episode_phonemes, subject_style
from synthesis.headbrow import SegmentLibrary, select_segments
from synthesis.headbrow.costs import continuity_cost
from synthesis.headbrow.joins import (
    HEAD,
    best_predecessors,
    fill_predecessors,
    join_costs,
    join_table,
    step_loop,
)
from synthesis.headbrow.online import OnlineSelection
from synthesis.io import read_request
from synthesis.model import LaughRequest, Phoneme
from synthesis.phonemes import PHONEMES

LAUGHS = sorted((Path(__file__).parents[2] / "assets" / "laughs").glob("*.json"))


def dense_predecessors(
    last: np.ndarray, first: np.ndarray, cost: np.ndarray, weight: float
) -> tuple[np.ndarray, np.ndarray]:
    """min_i and argmin_i of cost_i + weight ‖last_i − first_j‖², over every pair."""
    pair = cost[None, :] + weight * continuity_cost(last[None, :, :], first[:, None, :])
    return pair.argmin(axis=1), pair.min(axis=1)


def clustered_points(rng: np.random.Generator, n: int) -> np.ndarray:
    """Positions in a few tight clusters, so near-equal join costs are common."""
    centres = rng.normal(0.0, 1.0, size=(4, 11))
    return centres[rng.integers(0, 4, size=n)] + rng.normal(0.0, 0.05, size=(n, 11))


def grammar_laughs(rng: np.random.Generator, count: int) -> list[LaughRequest]:
    style, calls = subject_style(rng), CallSampler(rng)
    return [
        LaughRequest(tuple(episode_phonemes(rng, style, calls)), intensity=float(rng.uniform()))
        for _ in range(count)
    ]


def test_a_join_table_holds_eq_8_in_ascending_order(rng: np.random.Generator) -> None:
    last, first = rng.normal(size=(40, 11)), rng.normal(size=(25, 11))
    table = join_table(last, first)
    order, costs = table.ranked()
    assert table.head_order.shape == (25, HEAD)
    direct = continuity_cost(last[None, :, :], first[:, None, :])
    np.testing.assert_allclose(join_costs(last, first), direct, rtol=1e-12)
    np.testing.assert_allclose(costs, np.sort(direct, axis=1), rtol=1e-12)
    np.testing.assert_array_equal(np.sort(order, axis=1), np.tile(np.arange(40), (25, 1)))
    np.testing.assert_allclose(
        np.take_along_axis(direct, order.astype(np.intp), axis=1), costs, rtol=1e-12
    )


@pytest.mark.parametrize("compiled", [True, False], ids=["numba", "python"])
@pytest.mark.parametrize("weight", [0.05, 0.5, 1.0, 0.0])
@pytest.mark.parametrize("spread", [0.01, 1.0, 30.0])
def test_a_step_equals_the_dense_minimum_over_every_pair(
    rng: np.random.Generator, weight: float, spread: float, compiled: bool
) -> None:
    for trial in range(40 if compiled else 8):
        n_previous, n_current = rng.integers(1, 3 * HEAD, size=2)
        points = clustered_points if trial % 2 else lambda g, n: g.normal(size=(n, 11))
        last, first = points(rng, n_previous), points(rng, n_current)
        cost = rng.exponential(spread, size=n_previous)
        target = rng.exponential(spread, size=n_current)
        table = join_table(last, first)
        if compiled or weight == 0.0:
            best, value = best_predecessors(table, cost, weight, target)
        else:
            best, value = np.empty(n_current, dtype=np.int64), np.empty(n_current)
            arrays = (table.head_order, table.head_costs, table.tail_order, table.tail_costs)
            assert step_loop(arrays, cost, weight, target, best, value, 0, 10**9)[0] == n_current
        want_best, want_value = dense_predecessors(last, first, cost, weight)
        np.testing.assert_allclose(value, want_value + target, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(best, want_best)


def test_equal_sums_keep_the_lower_index_like_a_dense_argmin() -> None:
    last = np.zeros((5, 11))  # five identical predecessors of equal cost: every sum ties
    first = np.ones((3, 11))
    best, value = best_predecessors(join_table(last, first), np.zeros(5), 0.5)
    assert best.tolist() == [0, 0, 0]
    np.testing.assert_allclose(value, 0.5 * 11)
    cost = np.array([3.0, 1.0, 2.0, 1.0, 1.0])  # the cheapest three tie: the lowest wins
    assert best_predecessors(join_table(last, first), cost, 0.5)[0].tolist() == [1, 1, 1]


def brute_force_indices(library: SegmentLibrary, request: LaughRequest, gamma: float) -> tuple:
    """The exact minimum of eq. 4 over every sequence, by one broadcast sum (3 phonemes)."""
    views = [library.view(label) for label in request.labels]
    d = [
        gamma * np.expm1(np.abs(v.durations - p.duration))
        for v, p in zip(views, request.phonemes, strict=True)
    ]
    j01 = continuity_cost(views[0].last[:, None, :], views[1].first[None, :, :])
    j12 = continuity_cost(views[1].last[:, None, :], views[2].first[None, :, :])
    w = 1.0 - gamma
    total = (
        d[0][:, None, None] + d[1][None, :, None] + d[2][None, None, :]
        + w * j01[:, :, None] + w * j12[None, :, :]
    )  # fmt: skip
    flat = np.unravel_index(int(np.argmin(total)), total.shape)
    return tuple(int(v.indices[j]) for v, j in zip(views, flat, strict=True))


def random_library(
    rng: np.random.Generator, counts: dict[str, int], lengths: np.ndarray
) -> SegmentLibrary:
    """``counts[label]`` random segments per class, of ``lengths`` frames each."""
    labels = [label for label, n in counts.items() for _ in range(n)]
    return SegmentLibrary(
        frames=rng.normal(size=(int(lengths.sum()), 11)),
        offsets=np.concatenate([[0], np.cumsum(lengths)]),
        durations=rng.uniform(0.04, 0.6, size=len(labels)),
        labels=np.array(labels),
        intensities=rng.uniform(size=len(labels)),
        scales=np.ones(11),
    )


@pytest.mark.parametrize("gamma", [0.5, 0.95, 0.99])
def test_viterbi_equals_brute_force_on_three_phonemes_of_many_candidates(
    rng: np.random.Generator, gamma: float
) -> None:
    counts = {"silence": 90, "a": 70, "fricative": 60}
    library = random_library(rng, counts, rng.integers(2, 5, size=sum(counts.values())))
    for _ in range(15):
        chosen = rng.choice(list(counts), size=3)
        request = LaughRequest(
            tuple(Phoneme(str(c), float(rng.uniform(0.03, 0.7))) for c in chosen)
        )
        assert select_segments(library, request, gamma=gamma).indices == brute_force_indices(
            library, request, gamma
        )


@pytest.mark.parametrize("path", LAUGHS, ids=[p.stem for p in LAUGHS])
def test_viterbi_equals_the_reference_on_every_shipped_laugh(path: Path) -> None:
    library = default_model().headbrow
    request = read_request(path)
    for gamma in (0.95, 0.5, 0.8):
        chosen = select_segments(library, request, gamma=gamma)
        assert chosen.indices == reference_viterbi(library, request, gamma)


@pytest.mark.slow
def test_viterbi_equals_the_reference_on_random_requests(rng: np.random.Generator) -> None:
    library = default_model().headbrow
    requests = grammar_laughs(rng, 25)
    for _ in range(15):  # any class after any class, durations of any phoneme
        labels = rng.choice(PHONEMES, size=int(rng.integers(1, 30)))
        durations = rng.uniform(0.02, 2.0, size=labels.size)
        requests.append(LaughRequest(tuple(map(Phoneme, labels.tolist(), durations.tolist()))))
    for request in requests:
        gamma = float(rng.choice([0.95, rng.uniform(0.3, 1.0)]))
        want = reference_viterbi(library, request, gamma)
        assert select_segments(library, request, gamma=gamma).indices == want
        online = OnlineSelection(library, request, gamma=gamma)
        assert tuple(online.index(k) for k in range(len(request.phonemes))) == want


def test_online_choices_equal_the_offline_ones_through_a_single_candidate(
    rng: np.random.Generator,
) -> None:
    counts = {"silence": 50, "click": 1, "a": 40}  # every path passes the one click
    library = random_library(rng, counts, np.full(sum(counts.values()), 2))
    for _ in range(10):
        chosen = rng.choice(list(counts), size=12)
        durations = rng.uniform(0.03, 0.7, size=12)
        request = LaughRequest(tuple(map(Phoneme, chosen.tolist(), durations.tolist())))
        online = OnlineSelection(library, request)
        decided = []
        for k in range(12):
            decided.append(online.index(k))
            online.advance()
        assert tuple(decided) == select_segments(library, request).indices


def test_steps_spread_over_frames_give_the_offline_choices(rng: np.random.Generator) -> None:
    library = default_model().headbrow  # silence has 719 candidates: > ADVANCE_ROWS
    for request in grammar_laughs(rng, 6):
        online = OnlineSelection(library, request)
        decided = []
        for k in range(len(request.phonemes)):
            for _ in range(int(rng.integers(0, 4))):  # a few frames per phoneme, as live
                online.advance()
            decided.append(online.index(k))
        assert tuple(decided) == select_segments(library, request).indices


def test_a_step_done_in_pieces_equals_the_step_at_once(rng: np.random.Generator) -> None:
    last, first = clustered_points(rng, 80), clustered_points(rng, 70)
    table, cost, target = join_table(last, first), rng.exponential(size=80), rng.uniform(size=70)
    want_best, want_value = best_predecessors(table, cost, 0.05, target)
    best, value, start, pieces = np.empty(70, dtype=np.int64), np.empty(70), 0, 0
    while start < 70:
        start, looked = fill_predecessors(
            table, cost, 0.05, target, best, value, start=start, budget=50
        )
        assert looked >= 1
        pieces += 1
    assert pieces > 3
    np.testing.assert_array_equal(best, want_best)
    np.testing.assert_array_equal(value, want_value)
