"""Summary of a corpus: episodes, subjects, seconds and the count of each pseudo-phoneme."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

from synthesis.corpus.format import open_corpus, read_segmentation
from synthesis.phonemes import PHONEMES


def corpus_info(root: str | Path) -> dict[str, Any]:
    """``{"episodes", "subjects", "seconds", "phonemes": {label: count}}`` from the segmentations.

    Reads only the manifest and the TextGrids (no audio analysis), so it is quick on any corpus.
    """
    corpus = open_corpus(root)
    counts: Counter[str] = Counter()
    seconds = 0.0
    for entry in corpus.entries:
        request = read_segmentation(corpus, entry)
        counts.update(request.labels)
        seconds += request.duration
    return {
        "episodes": len(corpus.entries),
        "subjects": len(corpus.subjects),
        "seconds": round(seconds, 3),
        "phonemes": {label: counts.get(label, 0) for label in PHONEMES},
    }
