"""The compiled loops give the bits of their plain form and of the array expressions they replaced.

The references here are the array formulations the loops were written from (stretching and
join ramps as whole-array operations, the PD recursion one float at a time), so a loop that
drifted from them — another operation order, a fused multiply-add, an off-by-one at a
boundary — fails with an exact comparison.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import filtfilt

import synthesis.body.controller as controller_module
import synthesis.headbrow.synthesize as synthesize_module
import synthesis.lipjaw.smoothing as smoothing_module
from synthesis import SynthesisError
from synthesis.body import BodyController
from synthesis.body.gains import DEFAULT_GAINS, discretise
from synthesis.bundle import default_model
from synthesis.corpus.grammar import CallSampler, episode_phonemes, subject_style
from synthesis.headbrow import select_segments
from synthesis.headbrow.library import SegmentLibrary
from synthesis.headbrow.synthesize import passes, sample_selection
from synthesis.layers import ChannelLayout
from synthesis.lipjaw.smoothing import critically_damped
from synthesis.model import LaughRequest


def grammar_laughs(rng: np.random.Generator, count: int) -> list[LaughRequest]:
    style, calls = subject_style(rng), CallSampler(rng)
    return [
        LaughRequest(tuple(episode_phonemes(rng, style, calls)), intensity=float(rng.uniform()))
        for _ in range(count)
    ]


def array_sampling(
    library: SegmentLibrary,
    request: LaughRequest,
    indices: np.ndarray,
    times: np.ndarray,
    *,
    scale: tuple[np.ndarray, np.ndarray],
    window: float,
) -> np.ndarray:  # fmt: skip
    """Head/brow sampling as whole-array expressions (the formulation the loops replaced)."""
    gains, shifts = scale
    bounds = request.boundaries
    k = np.minimum(np.searchsorted(bounds[1:], times, side="right"), bounds.size - 2)
    durations = np.diff(bounds)
    count = passes(durations, library.durations[indices])[k]
    progress = np.clip((times - bounds[k]) / durations[k], 0.0, 1.0) * count
    lap = np.minimum(np.floor(progress), count - 1)
    within = progress - lap
    u = np.where(lap % 2 == 0, within, 1.0 - within)
    start = library.offsets[indices[k]]
    length = library.offsets[indices[k] + 1] - start
    position = u * (length - 1)
    low = np.minimum(np.floor(position).astype(np.int64), length - 2)
    fraction = (position - low)[:, None]
    frames = library.frames
    values = frames[start + low] * (1.0 - fraction) + frames[start + low + 1] * fraction
    values = values * gains[k][:, None] + shifts[k]
    if window > 0 and indices.size > 1:
        first = frames[library.offsets[indices]] * gains[:, None] + shifts
        last = frames[library.offsets[indices + 1] - 1] * gains[:, None] + shifts
        jumps, joins, half = first[1:] - last[:-1], bounds[1:-1], window / 2.0
        low_frame = np.searchsorted(times, joins - half, side="right")
        counts = np.searchsorted(times, joins + half, side="left") - low_frame
        join = np.repeat(np.arange(joins.size), counts)
        frame = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        frame += low_frame[join]
        offset = times[frame] - joins[join]
        ramp = 0.5 * (1.0 - np.abs(offset) / half) * np.where(offset < 0, 1.0, -1.0)
        np.add.at(values, frame, ramp[:, None] * jumps[join])
    return values


@pytest.mark.parametrize("plain", [False, True], ids=["numba", "python"])
@pytest.mark.parametrize("fps", [25.0, 60.0])
@pytest.mark.parametrize("window", [0.0, 0.12, 0.4])
def test_head_brow_sampling_equals_the_array_expressions(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch, plain: bool, fps: float,
    window: float,
) -> None:  # fmt: skip
    if plain:
        monkeypatch.setattr(synthesize_module, "compiled", lambda loop: loop)
    library = default_model().headbrow
    for request in grammar_laughs(rng, 2 if plain else 5):
        indices = np.array(select_segments(library, request, method="random").indices)
        times = np.arange(round(request.duration * fps)) / fps
        times = times[int(rng.integers(0, times.size // 2)) :]  # a live block: a later start
        source = library.intensities[indices]
        ratio = (0.4 + request.intensity) / (0.4 + source)
        gains = np.clip(ratio, 0.5, 2.0)
        shifts = np.outer(request.intensity - source, library.intensity_slope)
        got = sample_selection(library, request, indices, times, smoothing_s=window)
        want = array_sampling(
            library, request, indices, times, scale=(gains, shifts), window=window
        )
        np.testing.assert_array_equal(got, want)


def float_recursion(head: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Both PD controllers one Python float at a time (the formulation the loop replaced)."""
    gains = DEFAULT_GAINS
    out = []
    for kp, kd in ((gains.torso_kp, gains.torso_kd), (gains.shoulder_kp, gains.shoulder_kd)):
        (a11, a12), (a21, a22) = discretise(kp, kd, fps)[0].tolist()
        b1, b2 = discretise(kp, kd, fps)[1].tolist()
        position = gains.torso_share * float(head[0]) if kp == gains.torso_kp else 0.0
        velocity, previous, values = 0.0, float(head[0]), []
        for value in head.tolist():
            speed = abs((value - previous) * fps)
            previous = value
            target = (
                gains.torso_share * value if kp == gains.torso_kp else gains.shoulder_gain * speed
            )
            position, velocity = (
                a11 * position + a12 * velocity + b1 * target,
                a21 * position + a22 * velocity + b2 * target,
            )
            values.append(position)
        out.append(np.array(values))
    return out[0], out[1]


@pytest.mark.parametrize("plain", [False, True], ids=["numba", "python"])
def test_pd_loop_equals_the_float_recursion(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch, plain: bool
) -> None:
    if plain:
        monkeypatch.setattr(controller_module, "compiled", lambda loop: loop)
    seen: list[tuple[np.ndarray, np.ndarray]] = []
    assemble = controller_module._assemble

    def keep(torso: np.ndarray, shoulder: np.ndarray, *rest: object) -> np.ndarray:
        seen.append((torso.copy(), shoulder.copy()))
        return assemble(torso, shoulder, *rest)  # type: ignore[arg-type]

    monkeypatch.setattr(controller_module, "_assemble", keep)
    head = np.cumsum(rng.normal(0, 0.01, size=300))
    body = BodyController(fps=25.0, seed=3, frames=head.size)
    for block in np.split(head, [1, 40, 41, 200]):  # blocks of any length, as live
        body.steps(block)
    torso, shoulder = (np.concatenate(parts) for parts in zip(*seen, strict=True))
    want_torso, want_shoulder = float_recursion(head, 25.0)
    np.testing.assert_array_equal(torso, want_torso)
    np.testing.assert_array_equal(shoulder, want_shoulder)


def test_noise_prepared_for_the_laugh_equals_noise_made_in_blocks(
    rng: np.random.Generator,
) -> None:
    head = np.cumsum(rng.normal(0, 0.01, size=700))  # longer than one live noise block
    prepared = BodyController(fps=30.0, seed=5, frames=head.size).steps(head)
    blocks = BodyController(fps=30.0, seed=5)
    np.testing.assert_array_equal(
        np.vstack([blocks.steps(b) for b in np.split(head, [3, 300, 301])]), prepared
    )


def test_a_layer_added_later_gives_the_sum_of_all_layers(rng: np.random.Generator) -> None:
    layers = [("a", "b", "close_l"), ("b", "c"), ("c", "a")]
    layout = ChannelLayout.of(layers)
    values = [rng.normal(size=(6, len(names))) for names in layers]
    rows = layout.apply([values[0], np.zeros((6, 2)), values[2]])
    layout.add(rows, 1, values[1])
    np.testing.assert_allclose(rows, layout.apply(values), rtol=0, atol=1e-14)
    with pytest.raises(SynthesisError, match="eyelid closures"):
        layout.add(rows, 0, values[0])


def test_request_boundaries_are_kept_and_cannot_be_changed() -> None:
    request = grammar_laughs(np.random.default_rng(2), 1)[0]
    assert request.boundaries is request.boundaries
    assert request.duration == sum(p.duration for p in request.phonemes)
    with pytest.raises(ValueError, match="read-only"):
        request.boundaries[0] = 1.0


@pytest.mark.parametrize("plain", [False, True], ids=["numba", "python"])
def test_the_articulators_filter_is_scipys_filtfilt(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch, plain: bool
) -> None:
    if plain:
        monkeypatch.setattr(smoothing_module, "compiled", lambda loop: loop)
    for frames, fps, seconds in [(2, 25.0, 0.015), (9, 30.0, 0.1), (250, 25.0, 0.015),
                                 (700, 60.0, 0.02), (40, 100.0, 0.02)]:  # fmt: skip
        values = rng.normal(0.0, 100.0, size=(frames, 22))
        alpha = float(np.exp(-1.0 / (seconds * fps)))
        pad = min(frames - 1, int(np.ceil(8 * seconds * fps)))
        want = filtfilt(
            [(1.0 - alpha) ** 2], [1.0, -2.0 * alpha, alpha**2], values, axis=0,
            padtype="constant", padlen=pad,
        )  # fmt: skip
        np.testing.assert_array_equal(critically_damped(values, fps, seconds), want)


def test_survivor_walks_agree_with_following_every_path(rng: np.random.Generator) -> None:
    from synthesis.compiled import compiled
    from synthesis.headbrow.merges import merge_loop, trace_loop

    for _ in range(200):
        sizes = rng.integers(1, 6, size=int(rng.integers(2, 9)))
        backs = np.zeros((sizes.size, sizes.max()), dtype=np.int64)
        for k in range(1, sizes.size):  # few predecessors: paths often merge
            backs[k - 1, : sizes[k]] = rng.integers(0, min(2, sizes[k - 1]), size=sizes[k])
        newest, first = sizes.size - 1, int(rng.integers(0, sizes.size))
        paths = []  # every newest candidate's whole path, followed one step at a time
        for i in range(sizes[newest]):
            path = [i]
            for k in range(newest, 0, -1):
                path.append(int(backs[k - 1, path[-1]]))
            paths.append(path[::-1])
        merged = [s for s in range(first, newest + 1) if len({p[s] for p in paths}) == 1]
        want = (paths[0][max(merged)], max(merged)) if merged else (-1, -1)
        for loop in (merge_loop, compiled(merge_loop)):
            assert tuple(loop(backs, sizes, newest, first)) == want
        step = int(rng.integers(0, newest + 1))
        for loop in (trace_loop, compiled(trace_loop)):
            out = np.empty(sizes[newest], dtype=np.int64)
            loop(backs, newest, step, out)
            assert out.tolist() == [p[step] for p in paths]
