"""A stochastic laughter grammar: onset, bouts of calls, inhalations, offset.

The probabilities are calibrated so that a corpus of about 100 episodes reproduces the shares of
the paper's head-tracked AVLaughterCycle sub-corpus (section 3): per episode the expected counts
are 7.3 silences, 5.1 fricatives, 5.7 voiced calls, 1.05 ``ne``, 0.45 plosives, 0.27 clicks and
0.09 glottal stops; ``vowel`` never occurs. The calibration is written out in
``docs/simulated-corpus.md``.

Structure of an episode (facts from ``research/laughter.md``)::

    onset      silence, sometimes followed by an inhalation (fricative)
    bout × B   calls: [consonant] voiced-nucleus [silence]
    between    silence + inhalation (fricative or ne)
    offset     inhalation (fricative or ne), then silence
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synthesis.model import Phoneme

NUCLEUS_COUNTS: dict[str, int] = {
    "ic": 162,
    "a": 144,
    "nasal": 126,
    "e": 87,
    "grunt": 24,
    "o": 15,
    "cackle": 10,
}
"""Voiced call nuclei and their counts in the paper's corpus (their relative shares are used)."""

PRE_CALL: dict[str, float] = {
    "fricative": 0.69,  # the /h/ aspiration that precedes most calls
    "ne": 0.107,
    "plosive": 0.079,
    "click": 0.0475,
    "glotstop": 0.0158,
}
"""Probability of each consonant before a call (none otherwise)."""

POST_CALL_SILENCE = 0.9
ONSET_SILENCE = 0.9
ONSET_INHALATION = 0.3
FINAL_SILENCE = 0.9
FINAL_FRICATIVE = 0.7  # otherwise the final inhalation is a nasal 'ne'
BETWEEN_FRICATIVE = 0.6
BOUTS = (1, 2, 3)
BOUT_PROBABILITIES = (0.7, 0.25, 0.05)

DURATIONS: dict[str, tuple[float, float]] = {
    # label: (median seconds, log-normal sigma); fricative/ne depend on their role, see below
    "silence": (0.08, 0.45),
    "fricative": (0.06, 0.3),
    "ne": (0.07, 0.3),
    "plosive": (0.04, 0.25),
    "click": (0.03, 0.25),
    "glotstop": (0.04, 0.25),
    "ic": (0.09, 0.25),
    "a": (0.12, 0.25),
    "e": (0.11, 0.25),
    "o": (0.12, 0.25),
    "nasal": (0.15, 0.3),
    "grunt": (0.16, 0.3),
    "cackle": (0.08, 0.2),
    "vowel": (0.12, 0.25),
}
INHALATION_SECONDS = (0.38, 0.2)
ONSET_SILENCE_SECONDS = (0.3, 0.35)
FINAL_SILENCE_SECONDS = (0.3, 0.35)
PAUSE_SECONDS = (0.25, 0.35)
MIN_SECONDS = 0.02


@dataclass(frozen=True, slots=True)
class SubjectStyle:
    """How one simulated subject laughs.

    Parameters
    ----------
    tempo : float
        Duration multiplier (> 1 = slower laughs).
    """

    tempo: float


def subject_style(rng: np.random.Generator) -> SubjectStyle:
    """Draw a subject's laughing style."""
    return SubjectStyle(tempo=float(rng.uniform(0.9, 1.12)))


class QuotaSampler:
    """Draws labels so that their running shares track given weights closely.

    Independent draws would let a rare class (cackle: 10 of 568 calls) come out at half or
    twice its share in a 100-episode corpus; drawing each label in proportion to its current
    deficit keeps every share within a draw or two of its target while staying random.
    """

    def __init__(self, rng: np.random.Generator, weights: dict[str, float]) -> None:
        values = np.array(list(weights.values()), dtype=float)
        self._rng = rng
        self._labels = list(weights)
        self._shares = values / values.sum()
        self._drawn = np.zeros_like(values)

    def draw(self) -> str:
        deficit = self._shares * (self._drawn.sum() + 1.0) - self._drawn
        weights = np.clip(deficit, 0.0, None) + 1e-3
        index = int(self._rng.choice(len(weights), p=weights / weights.sum()))
        self._drawn[index] += 1.0
        return self._labels[index]


class CallSampler:
    """The call classes of one corpus: consonant before each call, and the voiced nucleus."""

    def __init__(self, rng: np.random.Generator) -> None:
        no_consonant = 1.0 - sum(PRE_CALL.values())
        self.consonants = QuotaSampler(rng, {**PRE_CALL, "": no_consonant})
        self.nuclei = QuotaSampler(rng, {k: float(v) for k, v in NUCLEUS_COUNTS.items()})


def _duration(rng: np.random.Generator, median_sigma: tuple[float, float], tempo: float) -> float:
    median, sigma = median_sigma
    return max(MIN_SECONDS, float(median * tempo * rng.lognormal(0.0, sigma)))


def _segment(rng: np.random.Generator, label: str, style: SubjectStyle) -> Phoneme:
    return Phoneme(label, _duration(rng, DURATIONS[label], style.tempo))


def _call(rng: np.random.Generator, style: SubjectStyle, calls: CallSampler) -> list[Phoneme]:
    segments = []
    consonant = calls.consonants.draw()
    if consonant:
        segments.append(_segment(rng, consonant, style))
    segments.append(_segment(rng, calls.nuclei.draw(), style))
    if rng.random() < POST_CALL_SILENCE:
        segments.append(_segment(rng, "silence", style))
    return segments


def _inhalation(rng: np.random.Generator, label: str, style: SubjectStyle) -> Phoneme:
    return Phoneme(label, _duration(rng, INHALATION_SECONDS, style.tempo))


def episode_phonemes(
    rng: np.random.Generator, style: SubjectStyle, calls: CallSampler
) -> list[Phoneme]:
    """One laugh episode's pseudo-phoneme sequence drawn from the grammar.

    ``calls`` is shared by all episodes of a corpus so that the call classes keep their shares.
    """
    segments: list[Phoneme] = []
    if rng.random() < ONSET_SILENCE:
        segments.append(Phoneme("silence", _duration(rng, ONSET_SILENCE_SECONDS, style.tempo)))
    if rng.random() < ONSET_INHALATION:
        segments.append(_inhalation(rng, "fricative", style))
    n_bouts = int(rng.choice(BOUTS, p=BOUT_PROBABILITIES))
    for bout in range(n_bouts):
        if bout > 0:
            segments.append(Phoneme("silence", _duration(rng, PAUSE_SECONDS, style.tempo)))
            label = "fricative" if rng.random() < BETWEEN_FRICATIVE else "ne"
            segments.append(_inhalation(rng, label, style))
        for _ in range(2 + int(rng.binomial(6, 0.37))):
            segments.extend(_call(rng, style, calls))
    label = "fricative" if rng.random() < FINAL_FRICATIVE else "ne"
    segments.append(_inhalation(rng, label, style))
    if rng.random() < FINAL_SILENCE:
        segments.append(Phoneme("silence", _duration(rng, FINAL_SILENCE_SECONDS, style.tempo)))
    return _merge_repeats(segments)


def _merge_repeats(segments: list[Phoneme]) -> list[Phoneme]:
    """Join consecutive segments of the same class: annotators label one interval for them."""
    merged: list[Phoneme] = []
    for segment in segments:
        if merged and merged[-1].label == segment.label:
            merged[-1] = Phoneme(segment.label, merged[-1].duration + segment.duration)
        else:
            merged.append(segment)
    return merged
