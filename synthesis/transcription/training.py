"""Training the transcriber on a corpus: each episode's features and labelled frames."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from synthesis.corpus.format import Episode
from synthesis.model import PROSODY_RATE, LaughRequest, Phoneme, Prosody
from synthesis.transcription.augment import change_voice, random_change
from synthesis.transcription.model import Transcriber, TranscriberStatistics


def frame_segments(request: LaughRequest, n_frames: int) -> list[tuple[int, int, str]]:
    """The request's segments on the 100 frames/s grid: ``(start, end, label)``, end exclusive.

    Frame ``i`` (time ``i / 100`` s) belongs to the segment holding that time; the last
    segment ends at ``n_frames``.
    """
    edges = np.rint(request.boundaries * PROSODY_RATE).astype(np.int64)
    edges[-1] = n_frames
    edges = np.minimum(edges, n_frames)
    return [
        (int(edges[i]), int(edges[i + 1]), p.label)
        for i, p in enumerate(request.phonemes)
        if edges[i + 1] > edges[i]
    ]


Labelled = tuple[np.ndarray, list[tuple[int, int, str]]]
AUGMENTED_COPIES = 1
"""Changed copies of each episode trained on besides the episode itself (two would add a few
points on another voice for half as much training time again; ``docs/transcription.md``)."""
CALIBRATION_RECORDINGS = 50
"""Training episodes decoded to learn the silence-edge offsets (evenly spread)."""


def calibration_sample(recordings: list[Labelled]) -> list[Labelled]:
    """At most :data:`CALIBRATION_RECORDINGS` of ``recordings``, evenly spread."""
    if len(recordings) <= CALIBRATION_RECORDINGS:
        return recordings
    chosen = np.linspace(0, len(recordings) - 1, CALIBRATION_RECORDINGS).round().astype(int)
    return [recordings[i] for i in chosen]


def recording_features(
    samples: np.ndarray, sample_rate: float, prosody: Prosody | None = None
) -> np.ndarray:
    """Features of a recording the way :func:`~synthesis.transcription.transcribe` reads it.

    ``prosody``: Praat's prosody of these samples when it is at hand (an episode's), else
    measured here.
    """
    from synthesis.prosody import extract_prosody
    from synthesis.transcription.features import frame_features

    if prosody is None:
        prosody = extract_prosody(samples - samples.mean(), sample_rate)
    return frame_features(samples, sample_rate, prosody)


def episode_features(episode: Episode, *, copies: int = 0) -> list[Labelled]:
    """An episode's frame features and labelled frames, and those of ``copies`` changed copies.

    The episode's own features use the Praat prosody its loader measured. The copies' changes
    are drawn from a generator seeded by the episode's id, so training is deterministic.
    """
    from synthesis.audio import read_audio

    samples, rate = read_audio(episode.audio_path)
    features = recording_features(samples, rate, episode.request.prosody)
    out = [(features, frame_segments(episode.request, features.shape[0]))]
    seed = [int.from_bytes(episode.id.encode()[-8:], "little"), len(episode.id)]
    rng = np.random.default_rng(seed)
    for copy in range(copies):
        change = random_change(rng)
        changed = change_voice(samples, round(rate), change, seed=copy)
        features = recording_features(changed, rate)
        stretched = _stretched(episode.request, change.factor)
        out.append((features, frame_segments(stretched, features.shape[0])))
    return out


def _stretched(request: LaughRequest, factor: float) -> LaughRequest:
    phonemes = tuple(Phoneme(p.label, p.duration / factor) for p in request.phonemes)
    return LaughRequest(phonemes, intensity=request.intensity)


def fit_transcriber(
    episodes: Iterable[Episode], *, copies: int = AUGMENTED_COPIES, **settings: float
) -> Transcriber:
    """A transcriber fitted on ``episodes`` and ``copies`` changed copies of each, calibrated.

    ``settings`` as for :class:`Transcriber`.
    """
    statistics = TranscriberStatistics.empty()
    originals = []
    for episode in episodes:
        labelled = episode_features(episode, copies=copies)
        for features, segments in labelled:
            statistics.add(features, segments)
        originals.append(labelled[0])
    transcriber = Transcriber(**settings).fit(statistics)  # type: ignore[arg-type]
    return transcriber.calibrate(calibration_sample(originals))
