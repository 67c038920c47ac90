"""Summary of a corpus: episodes, subjects, seconds and the count of each pseudo-phoneme."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

from synthesis.corpus.format import open_corpus
from synthesis.errors import SynthesisError
from synthesis.model import LaughRequest
from synthesis.phonemes import PHONEMES


def corpus_info(root: str | Path) -> dict[str, Any]:
    """``{"episodes", "subjects", "seconds", "phonemes": {label: count}}`` from the segmentations.

    Reads only the manifest and the TextGrids (no audio analysis), so it is quick on any corpus.
    """
    from synthesis.io.textgrid import read_intervals

    corpus = open_corpus(root)
    counts: Counter[str] = Counter()
    seconds = 0.0
    for entry in corpus.entries:
        path = corpus.root / entry.segmentation
        intervals = read_intervals(path)
        mapped = [(s, e, corpus.label_map.get(label, label)) for s, e, label in intervals]
        try:
            request = LaughRequest.from_intervals(mapped, intensity=entry.intensity)
        except SynthesisError as error:
            raise SynthesisError(f"{path}: {error}") from None
        counts.update(request.labels)
        seconds += request.duration
    return {
        "episodes": len(corpus.entries),
        "subjects": len(corpus.subjects),
        "seconds": round(seconds, 3),
        "phonemes": {label: counts.get(label, 0) for label in PHONEMES},
    }
