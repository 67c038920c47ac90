"""Head and eyebrow concatenation: the library, eqs. 4–8, the three selections, the synthesis."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from synthesis import SynthesisError
from synthesis.corpus import open_corpus, simulate_corpus
from synthesis.headbrow import (
    DEFAULT_GAMMA,
    HEAD_BROW_CHANNELS,
    MAX_STRETCH,
    SegmentLibrary,
    build_library,
    continuity_cost,
    duration_cost,
    render_selection,
    select_segments,
    synthesize_head_brow,
)
from synthesis.headbrow.build import cut_episode
from synthesis.headbrow.synthesize import passes
from synthesis.model import LaughRequest, Phoneme
from synthesis.phonemes import PHONEMES


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return simulate_corpus(tmp_path_factory.mktemp("headbrow") / "corpus", seed=5, episodes=12)


@pytest.fixture(scope="module")
def library(corpus: Path) -> SegmentLibrary:
    return build_library(open_corpus(corpus).episodes())


def synthetic_library(
    rng: np.random.Generator, counts: dict[str, int], *, spread: float = 1.0
) -> SegmentLibrary:
    """Segments of random length (2–6 samples), duration (0.04–0.6 s) and positions."""
    labels = [label for label, n in counts.items() for _ in range(n)]
    lengths = rng.integers(2, 7, size=len(labels))
    return SegmentLibrary(
        frames=rng.normal(0.0, spread, size=(int(lengths.sum()), 11)),
        offsets=np.concatenate([[0], np.cumsum(lengths)]),
        durations=rng.uniform(0.04, 0.6, size=len(labels)),
        labels=np.array(labels),
        intensities=rng.uniform(0.0, 1.0, size=len(labels)),
        scales=rng.uniform(0.5, 2.0, size=11),
    )


def request_of(pairs: list[tuple[str, float]], intensity: float = 0.8) -> LaughRequest:
    return LaughRequest(tuple(Phoneme(label, d) for label, d in pairs), intensity=intensity)


def random_request(rng: np.random.Generator, labels: list[str], k: int) -> LaughRequest:
    chosen = rng.choice(labels, size=k)
    return request_of([(str(c), float(rng.uniform(0.03, 0.7))) for c in chosen])


def brute_force(library: SegmentLibrary, request: LaughRequest, gamma: float) -> float:
    views = [library.view(label) for label in request.labels]
    durations = [p.duration for p in request.phonemes]
    best = math.inf
    for combo in itertools.product(*(v.indices for v in views)):
        dur = sum(
            math.exp(abs(library.durations[j] - d)) - 1.0
            for j, d in zip(combo, durations, strict=True)
        )
        cont = sum(
            float(np.sum((library.last_normalized[a] - library.first_normalized[b]) ** 2))
            for a, b in itertools.pairwise(combo)
        )
        best = min(best, gamma * dur + (1.0 - gamma) * cont)
    return best


# --- library -------------------------------------------------------------------------------


def test_library_holds_every_corpus_segment_grouped_by_class(
    corpus: Path, library: SegmentLibrary
) -> None:
    episodes = list(open_corpus(corpus).episodes())
    assert library.n_segments == sum(len(e.request.phonemes) for e in episodes)
    order = [PHONEMES.index(label) for label in library.labels]
    assert order == sorted(order)
    assert library.channels == HEAD_BROW_CHANNELS
    assert np.all(np.diff(library.offsets) >= 2)
    for j in (0, library.n_segments // 2, library.n_segments - 1):
        segment = library.segment(j)
        np.testing.assert_allclose(library.first_normalized[j], segment[0] / library.scales)
        np.testing.assert_allclose(library.last_normalized[j], segment[-1] / library.scales)
    np.testing.assert_allclose(library.scales, library.frames.std(axis=0))


def test_neighbouring_corpus_segments_join_without_a_jump(corpus: Path) -> None:
    episode = next(iter(open_corpus(corpus).episodes()))
    cut = cut_episode(episode)
    ends = np.cumsum(cut.lengths)
    np.testing.assert_allclose(cut.frames[ends[:-1] - 1], cut.frames[ends[:-1]], atol=1e-12)
    np.testing.assert_allclose(cut.durations, [p.duration for p in episode.request.phonemes])


def test_library_round_trips_through_an_npz_without_pickles(
    library: SegmentLibrary, tmp_path: Path
) -> None:
    path = tmp_path / "library.npz"
    np.savez(path, **library.to_arrays())
    with np.load(path, allow_pickle=False) as data:
        loaded = SegmentLibrary.from_arrays(dict(data))
    for name in ("frames", "offsets", "durations", "labels", "intensities", "scales"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(library, name))
    request = request_of([("silence", 0.2), ("fricative", 0.07), ("a", 0.12), ("silence", 0.3)])
    assert select_segments(loaded, request) == select_segments(library, request)


def test_malformed_library_arrays_are_refused(library: SegmentLibrary) -> None:
    arrays = library.to_arrays()
    with pytest.raises(SynthesisError, match="lacks"):
        SegmentLibrary.from_arrays({k: v for k, v in arrays.items() if k != "offsets"})
    with pytest.raises(SynthesisError, match="version"):
        SegmentLibrary.from_arrays({**arrays, "version": np.array(99)})
    with pytest.raises(SynthesisError, match="unknown"):
        SegmentLibrary.from_arrays({**arrays, "labels": np.full(library.n_segments, "hiccup")})
    with pytest.raises(SynthesisError, match="tile"):
        SegmentLibrary.from_arrays({**arrays, "offsets": arrays["offsets"][:-1]})
    with pytest.raises(SynthesisError, match="zero segments"):
        build_library([])


# --- costs ----------------------------------------------------------------------------------


def test_elementary_costs_are_eqs_7_and_8() -> None:
    assert float(duration_cost(0.3, 0.1)) == pytest.approx(math.exp(0.2) - 1.0, rel=1e-15)
    assert float(duration_cost(0.1, 0.3)) == pytest.approx(math.exp(0.2) - 1.0, rel=1e-15)
    assert float(duration_cost(0.25, 0.25)) == 0.0
    last, first = np.arange(11.0), np.arange(11.0) + 0.5
    assert float(continuity_cost(last, first)) == pytest.approx(11 * 0.25)


def test_selection_cost_is_eq_4(rng: np.random.Generator) -> None:
    library = synthetic_library(rng, {"silence": 5, "a": 4, "fricative": 3})
    request = random_request(rng, ["silence", "a", "fricative"], 6)
    gamma = 0.7
    for method in ("viterbi", "greedy", "random"):
        chosen = select_segments(library, request, gamma=gamma, method=method, seed=3)
        index = list(chosen.indices)
        dur = [
            math.exp(abs(library.durations[j] - p.duration)) - 1.0
            for j, p in zip(index, request.phonemes, strict=True)
        ]
        cont = [
            float(np.sum((library.segment(a)[-1] / library.scales
                          - library.segment(b)[0] / library.scales) ** 2))
            for a, b in itertools.pairwise(index)
        ]  # fmt: skip
        np.testing.assert_allclose(chosen.duration_costs, dur, rtol=1e-12)
        np.testing.assert_allclose(chosen.continuity_costs, cont, rtol=1e-12)
        assert chosen.cost == pytest.approx(gamma * sum(dur) + (1 - gamma) * sum(cont))
        assert chosen.method == method
        assert chosen.gamma == gamma
        for j, label in zip(index, request.labels, strict=True):
            assert library.labels[j] == label


# --- selection ------------------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    k=st.integers(1, 12),
    classes=st.integers(1, 4),
    gamma=st.floats(0.0, 1.0),
)
def test_viterbi_is_never_worse_than_greedy_or_random(
    seed: int, k: int, classes: int, gamma: float
) -> None:
    rng = np.random.default_rng(seed)
    labels = list(PHONEMES[:classes])
    counts = {label: int(rng.integers(1, 40)) for label in labels}
    library = synthetic_library(rng, counts, spread=float(rng.uniform(0.1, 3.0)))
    request = random_request(rng, labels, k)
    viterbi = select_segments(library, request, gamma=gamma)
    greedy = select_segments(library, request, gamma=gamma, method="greedy")
    random = select_segments(library, request, gamma=gamma, method="random", seed=seed)
    assert viterbi.cost <= greedy.cost + 1e-9 * (1 + greedy.cost)
    assert viterbi.cost <= random.cost + 1e-9 * (1 + random.cost)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 4), gamma=st.floats(0.0, 1.0))
def test_viterbi_equals_brute_force_on_small_cases(seed: int, k: int, gamma: float) -> None:
    rng = np.random.default_rng(seed)
    library = synthetic_library(rng, {"silence": int(rng.integers(1, 6)), "a": 3, "ne": 4})
    request = random_request(rng, ["silence", "a", "ne"], k)
    chosen = select_segments(library, request, gamma=gamma)
    assert chosen.cost == pytest.approx(brute_force(library, request, gamma), rel=1e-9, abs=1e-12)


def test_greedy_takes_the_papers_local_choice(rng: np.random.Generator) -> None:
    library = synthetic_library(rng, {"silence": 30, "a": 20, "ic": 10})
    request = random_request(rng, ["silence", "a", "ic"], 10)
    gamma = 0.8
    chosen = select_segments(library, request, gamma=gamma, method="greedy").indices
    previous = None
    for j, phoneme in zip(chosen, request.phonemes, strict=True):
        candidates = np.flatnonzero(library.labels == phoneme.label)
        local = gamma * duration_cost(library.durations[candidates], phoneme.duration)
        if previous is not None:
            local = local + (1 - gamma) * continuity_cost(
                library.last_normalized[previous], library.first_normalized[candidates]
            )
        assert j == candidates[int(np.argmin(local))]
        previous = j


def test_random_selection_is_seeded(rng: np.random.Generator) -> None:
    library = synthetic_library(rng, {"silence": 30, "a": 20})
    request = random_request(rng, ["silence", "a"], 20)
    first = select_segments(library, request, method="random", seed=4)
    assert first == select_segments(library, request, method="random", seed=4)
    assert first.indices != select_segments(library, request, method="random", seed=5).indices


def test_viterbi_copes_with_thousands_of_segments(rng: np.random.Generator) -> None:
    counts = {"silence": 1800, "fricative": 1300, "a": 400, "ic": 450, "nasal": 350,
              "e": 250, "ne": 250, "plosive": 100, "click": 50, "grunt": 50}  # fmt: skip
    library = synthetic_library(rng, counts)
    assert library.n_segments == 5000
    request = random_request(rng, list(counts), 60)
    viterbi = select_segments(library, request)
    greedy = select_segments(library, request, method="greedy")
    assert viterbi.cost <= greedy.cost + 1e-9


def test_a_class_without_segments_falls_back_to_similar_ones(rng: np.random.Generator) -> None:
    library = synthetic_library(rng, {"silence": 5, "a": 4, "e": 3, "fricative": 2})
    request = request_of([("silence", 0.2), ("vowel", 0.15), ("glotstop", 0.05), ("o", 0.1)])
    chosen = select_segments(library, request)
    used = [str(library.labels[j]) for j in chosen.indices]
    assert used[1] in {"a", "e"}
    assert library.view("vowel").source == ("a", "e")
    assert used[3] == "a"
    only_silence = synthetic_library(rng, {"silence": 3})
    track, _ = synthesize_head_brow(only_silence, request, fps=25)
    assert np.all(np.isfinite(track.values))


def test_bad_options_are_refused(library: SegmentLibrary) -> None:
    request = request_of([("a", 0.1)])
    with pytest.raises(SynthesisError, match=r"gamma=1\.5"):
        select_segments(library, request, gamma=1.5)
    with pytest.raises(SynthesisError, match="'best'"):
        select_segments(library, request, method="best")  # type: ignore[arg-type]
    with pytest.raises(SynthesisError, match="fps=0"):
        synthesize_head_brow(library, request, fps=0)
    with pytest.raises(SynthesisError, match="smoothing_s=-1"):
        synthesize_head_brow(library, request, fps=25, smoothing_s=-1)


# --- synthesis ------------------------------------------------------------------------------


@pytest.mark.parametrize("fps", [10.0, 25.0, 29.97, 60.0, 120.0])
def test_stretching_gives_the_requested_frame_count(
    library: SegmentLibrary, rng: np.random.Generator, fps: float
) -> None:
    for _ in range(5):
        request = random_request(rng, list(PHONEMES), int(rng.integers(1, 30)))
        track, selection = synthesize_head_brow(library, request, fps=fps)
        assert track.n_frames == round(request.duration * fps)
        assert track.fps == fps
        assert track.names == HEAD_BROW_CHANNELS
        assert np.all(np.isfinite(track.values))
        assert len(selection.indices) == len(request.phonemes)
        assert selection.gamma == DEFAULT_GAMMA


def step_library(values: list[float], durations: list[float]) -> SegmentLibrary:
    """Constant segments (value v on every channel) labelled 'a'."""
    frames = np.repeat(np.array(values, dtype=float), 2)[:, None] * np.ones(11)
    return SegmentLibrary(
        frames=frames,
        offsets=np.arange(0, 2 * len(values) + 1, 2),
        durations=np.array(durations),
        labels=np.full(len(values), "a"),
        intensities=np.full(len(values), 0.8),
        scales=np.ones(11),
    )


@pytest.mark.parametrize("fps", [25.0, 60.0, 120.0])
def test_joins_are_smoothed_by_linear_ramps(fps: float) -> None:
    library = step_library([0.0, 1.0], [0.4, 0.4])
    request = request_of([("a", 0.4)] * 6)
    selection = select_segments(library, request, gamma=1.0, method="random", seed=1)
    raw = render_selection(library, request, selection, fps=fps, smoothing_s=0.0)
    window = 0.12
    smooth = render_selection(library, request, selection, fps=fps, smoothing_s=window)
    raw_jump = np.abs(np.diff(raw.values, axis=0)).max()
    smooth_jump = np.abs(np.diff(smooth.values, axis=0)).max()
    assert raw_jump == pytest.approx(1.0)
    assert smooth_jump <= raw_jump / (fps * window) + 1e-9
    far = np.abs((np.arange(raw.n_frames) / fps + 0.2) % 0.4 - 0.2) > window / 2 + 1e-9
    np.testing.assert_allclose(smooth.values[far], raw.values[far])


def test_a_very_long_phoneme_plays_its_segment_back_and_forth(
    rng: np.random.Generator,
) -> None:
    library = synthetic_library(rng, {"silence": 4, "a": 3})
    request = request_of([("a", 0.1), ("silence", 5.0), ("a", 0.1)])
    selection = select_segments(library, request)
    track = render_selection(
        library, request, selection, fps=25, smoothing_s=0.0, apply_intensity=False
    )
    assert track.n_frames == 130
    long = selection.indices[1]
    segment = library.segment(long)
    inside = track.values[3:128]  # frames at 0.12 s .. 5.08 s
    assert np.all(inside.min(axis=0) >= segment.min(axis=0) - 1e-9)
    assert np.all(inside.max(axis=0) <= segment.max(axis=0) + 1e-9)
    count = int(passes(np.array(5.0), library.durations[long]))
    assert count % 2 == 1
    assert count > 1
    assert 5.0 / count <= MAX_STRETCH * library.durations[long] + 1e-12
    # Continuous inside: no step larger than the segment's own largest step, sped up.
    step = np.abs(np.diff(segment, axis=0)).max() / (len(segment) - 1)
    speed = (len(segment) - 1) * count / 5.0 / 25.0
    assert np.abs(np.diff(inside, axis=0)).max() <= step * (len(segment) - 1) * speed + 1e-9


def test_pass_counts_keep_every_pass_within_the_stretch_limit() -> None:
    segment = np.full(400, 0.1)
    phoneme = np.linspace(0.01, 10.0, 400)
    count = passes(phoneme, segment)
    assert np.all(count % 2 == 1)
    assert np.all(phoneme / count <= MAX_STRETCH * segment + 1e-12)
    assert np.all((count == 1) | (phoneme / count >= segment - 1e-12))


def test_intensity_scales_the_motion_and_brings_the_frown(library: SegmentLibrary) -> None:
    pairs = [("silence", 0.2), ("fricative", 0.07), ("a", 0.15), ("ic", 0.1), ("silence", 0.3)]
    calm, chosen = synthesize_head_brow(library, request_of(pairs * 3, intensity=0.1), fps=25)
    strong, again = synthesize_head_brow(library, request_of(pairs * 3, intensity=1.0), fps=25)
    assert chosen == again
    assert strong.values.std(axis=0).mean() > 1.2 * calm.values.std(axis=0).mean()
    # Strong laughs tilt the head back (negative pitch) and frown (brows squeezed, inner down).
    assert library.intensity_slope[HEAD_BROW_CHANNELS.index("head_pitch")] < 0
    assert library.intensity_slope[HEAD_BROW_CHANNELS.index("squeeze_l_eyebrow")] > 0
    for name, sign in (("head_pitch", -1), ("squeeze_l_eyebrow", 1), ("squeeze_r_eyebrow", 1)):
        assert sign * (strong.column(name).mean() - calm.column(name).mean()) > 0, name


def test_intensity_slope_is_the_pose_change_per_unit_intensity(rng: np.random.Generator) -> None:
    flat = synthetic_library(rng, {"a": 50})
    tilt = np.arange(11.0) - 5.0
    lengths = np.diff(flat.offsets)
    frames = flat.frames + np.repeat(np.outer(flat.intensities, tilt), lengths, axis=0)
    sloped = SegmentLibrary(
        frames=frames,
        offsets=flat.offsets,
        durations=flat.durations,
        labels=flat.labels,
        intensities=flat.intensities,
        scales=flat.scales,
    )
    np.testing.assert_allclose(sloped.intensity_slope - flat.intensity_slope, tilt, atol=1e-9)
    same = synthetic_library(rng, {"a": 5})
    constant = SegmentLibrary(
        frames=same.frames,
        offsets=same.offsets,
        durations=same.durations,
        labels=same.labels,
        intensities=np.full(5, 0.5),
        scales=same.scales,
    )
    np.testing.assert_array_equal(constant.intensity_slope, 0.0)


def test_default_corpus_library_beats_random_choice(library: SegmentLibrary) -> None:
    request = request_of([("silence", 0.3), ("fricative", 0.06), ("a", 0.12), ("silence", 0.08),
                          ("fricative", 0.05), ("ic", 0.09), ("silence", 0.4)])  # fmt: skip
    viterbi = select_segments(library, request)
    random = select_segments(library, request, method="random")
    assert viterbi.cost < random.cost
    assert viterbi.continuity_cost < random.continuity_cost
