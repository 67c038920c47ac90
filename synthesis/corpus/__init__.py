"""Laughter corpora: the documented format, its streaming loader, and the simulated corpus.

Public API: open_corpus, Corpus, Episode, Subject, corpus_info, simulate_corpus, read_label_map.
"""

from synthesis.corpus.format import Corpus, Episode, Subject, open_corpus, read_label_map
from synthesis.corpus.info import corpus_info
from synthesis.corpus.simulate import simulate_corpus

__all__ = [
    "Corpus",
    "Episode",
    "Subject",
    "corpus_info",
    "open_corpus",
    "read_label_map",
    "simulate_corpus",
]
