"""Building a segment library by streaming corpus episodes."""

from __future__ import annotations

from collections.abc import Iterable

from synthesis.corpus import Episode
from synthesis.errors import SynthesisError
from synthesis.headbrow.library import (
    EpisodeSegments,
    SegmentLibrary,
    cut_segments,
    library_from_cuts,
)


def cut_episode(episode: Episode) -> EpisodeSegments:
    """The head/brow segments of one corpus episode, cut at its segmentation boundaries."""
    try:
        return cut_segments(
            episode.motion,
            episode.request.boundaries,
            episode.request.labels,
            intensity=episode.request.intensity,
        )
    except SynthesisError as error:
        raise SynthesisError(f"episode {episode.id!r}: {error}") from None


def build_library(episodes: Iterable[Episode]) -> SegmentLibrary:
    """Cut every episode at its pseudo-phoneme boundaries into one segment library.

    Episodes are consumed one at a time (pass ``open_corpus(dir).episodes()``); only the cut
    head/brow samples are kept.

    Parameters
    ----------
    episodes : iterable of Episode

    Returns
    -------
    SegmentLibrary

    Raises
    ------
    SynthesisError
        If there is no segment at all, or an episode's motion lacks a head/brow channel.
    """
    return library_from_cuts(cut_episode(e) for e in episodes)
