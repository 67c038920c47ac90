"""Online segment choice: committed decisions equal the offline exact (and greedy) choice."""

from __future__ import annotations

import numpy as np
import pytest

from synthesis import LaughRequest, Phoneme
from synthesis.bundle import default_model
from synthesis.corpus.grammar import CallSampler, episode_phonemes, subject_style
from synthesis.headbrow import select_segments
from synthesis.headbrow.online import OnlineSelection


def _laughs(rng: np.random.Generator, count: int) -> list[LaughRequest]:
    style, calls = subject_style(rng), CallSampler(rng)
    return [
        LaughRequest(tuple(episode_phonemes(rng, style, calls)), intensity=float(rng.uniform()))
        for _ in range(count)
    ]


@pytest.mark.parametrize("method", ["viterbi", "greedy"])
def test_online_choices_equal_the_offline_ones(rng: np.random.Generator, method: str) -> None:
    library = default_model().headbrow
    lags = []
    for request in _laughs(rng, 12):
        offline = select_segments(library, request, method=method)  # type: ignore[arg-type]
        online = OnlineSelection(library, request, method=method)
        first = online.index(0)
        lags.append(online.forward_steps)
        assert first == offline.indices[0]
        chosen = [online.index(k) for k in range(len(request.phonemes))]
        assert tuple(chosen) == offline.indices
    if method == "viterbi":  # survivors merge before the end of most laughs
        assert np.median(lags) < np.median([len(r.phonemes) for r in _laughs(rng, 12)])


def test_undecided_phonemes_get_placeholders() -> None:
    library = default_model().headbrow
    request = LaughRequest(tuple(Phoneme(x, 0.1) for x in ("a", "silence", "a", "fricative")))
    online = OnlineSelection(library, request)
    assert online.n_decided == 0
    assert online.indices(placeholder=-1).tolist() == [-1, -1, -1, -1]
    online.index(1)
    assert online.n_decided >= 2
    assert online.indices(placeholder=-1)[:2].min() >= 0
