"""Leave-one-subject-out evaluation of head/eyebrow segment selection (the paper, section 4.2).

For each subject, a library is built from the other subjects' episodes and every episode of the
held-out subject is synthesized from its pseudo-phonemes alone, by each selection method. Scores:

cost
    Eq. 4 of the chosen segments, averaged over the held-out requests.
join_jump
    ``‖last(s_{u−1}) − first(s_u)‖`` in the library's normalised units, before smoothing,
    averaged over all joins.
duration_error
    ``|d(s_u) − d(p_u)|`` in seconds, averaged over all phonemes.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from synthesis.corpus import open_corpus
from synthesis.errors import SynthesisError
from synthesis.headbrow.build import cut_episode
from synthesis.headbrow.library import EpisodeSegments, SegmentLibrary, library_from_cuts
from synthesis.headbrow.select import DEFAULT_GAMMA, METHODS, Method, select_segments
from synthesis.model import LaughRequest


def evaluate_headbrow(
    corpus_dir: str | Path, *, gamma: float = DEFAULT_GAMMA, seed: int = 0
) -> dict[str, dict[str, dict[str, float]]]:
    """Held-out eq. 4 cost, join jump and duration error of viterbi, greedy and random selection.

    Parameters
    ----------
    corpus_dir : str or Path
        A corpus in the laughlab format (at least two subjects).
    gamma : float
        Weight of the duration cost in eq. 4.
    seed : int
        Seeds the random baseline (request ``n`` of the evaluation uses ``seed + n``).

    Returns
    -------
    dict
        ``{"head_brow": {method: {"cost", "join_jump", "duration_error"}}}`` for the methods
        ``viterbi``, ``greedy`` and ``random``.
    """
    cuts: dict[str, list[EpisodeSegments]] = defaultdict(list)
    requests: dict[str, list[LaughRequest]] = defaultdict(list)
    for episode in open_corpus(corpus_dir).episodes():
        cuts[episode.subject].append(cut_episode(episode))
        requests[episode.subject].append(episode.request)
    subjects = sorted(cuts)
    if len(subjects) < 2:
        raise SynthesisError(
            f"{corpus_dir}: leave-one-subject-out needs at least 2 subjects (got {len(subjects)})"
        )
    scores: dict[str, dict[str, list[float]]] = {
        m: {"cost": [], "join_jump": [], "duration_error": []} for m in METHODS
    }
    count = 0
    for held_out in subjects:
        library = library_from_cuts(c for s in subjects if s != held_out for c in cuts[s])
        for request in requests[held_out]:
            for method in METHODS:
                _score(scores[method], library, request, method, gamma=gamma, seed=seed + count)
            count += 1
    return {
        "head_brow": {
            method: {name: float(np.mean(values)) if values else 0.0 for name, values in s.items()}
            for method, s in scores.items()
        }
    }


def _score(
    into: dict[str, list[float]],
    library: SegmentLibrary,
    request: LaughRequest,
    method: Method,
    *,
    gamma: float,
    seed: int,
) -> None:
    selection = select_segments(library, request, gamma=gamma, method=method, seed=seed)
    chosen = library.durations[list(selection.indices)]
    wanted = np.array([p.duration for p in request.phonemes])
    into["cost"].append(selection.cost)
    into["join_jump"].extend(_sqrt(selection.continuity_costs))
    into["duration_error"].extend(np.abs(chosen - wanted).tolist())


def _sqrt(values: Iterable[float]) -> list[float]:
    return np.sqrt(np.maximum(np.array(list(values), dtype=float), 0.0)).tolist()
