"""Praat TextGrids (``.TextGrid``): an interval tier of pseudo-phoneme labels.

Both of Praat's text forms are read, the long one (``xmin = 0``, ``intervals [1]:`` ...) and the
short one (bare values, one per line), in UTF-8 or UTF-16 (Praat's choice for non-ASCII labels).
Binary TextGrids are refused: save them as text in Praat.

The tier read is the first interval tier named like a phone tier (``phones``, ``phonemes``,
``laugh``, ... see :data:`PHONE_TIER_NAMES`, case-insensitive), else the first interval tier.
The phonemes run from t = 0; empty intervals are silence, and so is time a tier leaves
without an interval (ELAN's exports start the first interval after 0 and skip unlabelled
stretches; Praat's own tiers have none). Errors name the tier and the interval as Praat does,
counting from 1: ``tier 1 ('phone'): intervals [2] (0.3154-0.3853 s): unknown pseudo-phoneme
label ('m')``. TextGrids hold no prosody: give a recording with ``wav=``.

Reading uses a strict reader of Praat's token stream rather than praatio's, which stops silently
at a truncated short-form file and drops minus signs from times; writing uses praatio, whose
output Praat opens. Times are written rounded to 1e-12 s.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.io._common import RequestParts, located, parse_number, quote, read_text
from synthesis.model import LaughRequest

PHONE_TIER_NAMES = frozenset(
    {"phones", "phone", "phonemes", "phoneme", "pseudo-phonemes", "pseudophonemes", "laugh"}
    | {"laughs", "laughter", "labels"}
)
"""Tier names (lower case) preferred over other interval tiers."""

TIER_NAME = "phonemes"
"""Name of the interval tier laughlab writes."""

# Praat's text forms are one stream of quoted strings, numbers and <flags>; the long form adds
# "key =" words and "[n]" indices around them, which the stream skips.
_TOKEN = re.compile(
    r'"((?:[^"]|"")*)"'
    r"|(<exists>|<absent>)"
    r"|(?<![\w.])([-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
    r"|[-+]?(?:inf|infinity|nan))(?![\w.])"  # so that "xmax = nan" is named as not finite
    r"|\[[^\]\n]*\]"
)


def read(path: Path) -> RequestParts:
    """Read a TextGrid's phone tier (errors are not yet prefixed with ``path``)."""
    return parse(read_text(path))


def read_intervals(path: Path) -> list[tuple[float, float, str]]:
    """The phone tier's ``(start, end, label)`` intervals with labels as written in the file.

    For corpora whose labels go through a label map before they become pseudo-phonemes;
    time the tier leaves without an interval comes as an empty label. Errors are prefixed
    with ``path``.
    """
    with located(path):
        return [interval for interval, _ in parse_intervals(read_text(path))]


def parse(text: str) -> RequestParts:
    """Parse the text of a TextGrid (long or short form)."""
    named = parse_intervals(text)
    intervals, names = [interval for interval, _ in named], [name for _, name in named]
    request = LaughRequest.from_intervals(intervals, tolerance=1e-6, names=names)
    return RequestParts(request.phonemes)


def parse_intervals(text: str) -> list[tuple[tuple[float, float, str], str]]:
    """The phone tier's intervals, gaps filled with silence, each with the name Praat gives it."""
    if '"ooTextFile' not in text[:1000]:
        start = text.lstrip()[:20]
        raise SynthesisError(
            f'not a Praat text file (no "ooTextFile" header; starts {quote(start)})'
        )
    tokens = _Tokens(text)
    file_type = tokens.string("the file type")
    if not file_type.startswith("ooTextFile"):
        raise SynthesisError(f"not a Praat text file (file type {quote(file_type)})")
    object_class = tokens.string("the object class")
    if object_class != "TextGrid":
        raise SynthesisError(f"not a TextGrid (object class {quote(object_class)})")
    tokens.number("the TextGrid's xmin")
    tokens.number("the TextGrid's xmax")
    if tokens.flag("the tiers flag") == "<absent>":
        raise SynthesisError("the TextGrid has no tiers (<absent>)")
    tiers = [_tier(tokens, i + 1) for i in range(tokens.count("the number of tiers"))]
    tokens.finish()
    number, name, intervals = _phone_tier(tiers)
    return _with_gaps(intervals, f"tier {number} ({quote(name)})")


def write(request: LaughRequest, path: Path, *, form: Literal["long", "short"] = "long") -> None:
    """Write the segments of ``request`` as a one-tier TextGrid (prosody is not written)."""
    from praatio import textgrid as praatio_textgrid

    # Picoseconds are far below any timing that matters and keep 0.36 from printing as
    # 0.36000000000000004 (a sum of float durations) in Praat.
    boundaries = np.round(request.boundaries, 12).tolist()
    entries = [
        (start, end, label)
        for start, end, label in zip(boundaries[:-1], boundaries[1:], request.labels, strict=True)
    ]
    grid = praatio_textgrid.Textgrid()
    grid.addTier(praatio_textgrid.IntervalTier(TIER_NAME, entries, 0.0, boundaries[-1]))
    grid.save(
        str(path),
        format="long_textgrid" if form == "long" else "short_textgrid",
        includeBlankSpaces=True,
        # praatio would otherwise merge intervals shorter than 1e-8 s into their neighbours.
        minimumIntervalLength=None,
    )


class _Tokens:
    """Praat's token stream, read front to back; running out means a truncated file."""

    def __init__(self, text: str) -> None:
        self._tokens = [
            (m.lastindex, m.group(m.lastindex))
            for m in _TOKEN.finditer(text)
            if m.lastindex is not None  # an "[n]" index
        ]
        self._position = 0

    def _next(self, kind: int, expected: str, what: str) -> str:
        if self._position >= len(self._tokens):
            raise SynthesisError(f"truncated TextGrid: it ends before {what}")
        found_kind, value = self._tokens[self._position]
        if found_kind != kind:
            raise SynthesisError(f"expected {expected} for {what}, found {quote(value)}")
        self._position += 1
        return value

    def string(self, what: str) -> str:
        return self._next(1, "a quoted string", what).replace('""', '"')

    def flag(self, what: str) -> str:
        return self._next(2, "<exists>", what)

    def number(self, what: str) -> float:
        return parse_number(self._next(3, "a number", what), what=what)

    def count(self, what: str) -> int:
        value = self.number(what)
        if value < 0 or value != int(value):
            raise SynthesisError(f"{what} must be a whole number >= 0 ({quote(value)})")
        return int(value)

    def finish(self) -> None:
        if self._position < len(self._tokens):
            value = self._tokens[self._position][1]
            raise SynthesisError(f"unexpected content after the last tier ({quote(value)})")


_Tier = tuple[str, str, list[tuple[float, float, str]]]


def _tier(tokens: _Tokens, number: int) -> _Tier:
    """One tier: class, name and its intervals (points of a TextTier are read and dropped)."""
    kind = tokens.string(f"the class of tier {number}")
    if kind not in {"IntervalTier", "TextTier"}:
        raise SynthesisError(f"tier {number} has an unknown class ({quote(kind)})")
    name = tokens.string(f"the name of tier {number}")
    where = f"tier {number} ({quote(name)})"
    tokens.number(f"the xmin of {where}")
    tokens.number(f"the xmax of {where}")
    size = tokens.count(f"the size of {where}")
    intervals = []
    for i in range(1, size + 1):
        if kind == "TextTier":
            tokens.number(f"point {i} of {where}")
            tokens.string(f"the mark of point {i} of {where}")
            continue
        start = tokens.number(f"the xmin of interval {i} of {where}")
        end = tokens.number(f"the xmax of interval {i} of {where}")
        intervals.append((start, end, tokens.string(f"the text of interval {i} of {where}")))
    return kind, name, intervals


def _phone_tier(tiers: list[_Tier]) -> tuple[int, str, list[tuple[float, float, str]]]:
    """The tier to read: its number (from 1), name and intervals."""
    interval_tiers = [
        (number, name, intervals)
        for number, (kind, name, intervals) in enumerate(tiers, start=1)
        if kind == "IntervalTier"
    ]
    if not interval_tiers:
        names = ", ".join(quote(name) for _, name, _ in tiers) or "none"
        raise SynthesisError(f"the TextGrid has no interval tier (tiers: {names})")
    for tier in interval_tiers:
        if tier[1].strip().lower() in PHONE_TIER_NAMES:
            return tier
    return interval_tiers[0]


def _with_gaps(
    intervals: list[tuple[float, float, str]], tier: str
) -> list[tuple[tuple[float, float, str], str]]:
    """Intervals named ``intervals [k]``, with an empty (silent) one wherever the tier has none.

    Praat never writes gaps, so a gap is an ELAN-style export's unlabelled time (its first
    interval may start after 0); overlaps are left for the request's own check.
    """
    if not intervals:
        raise SynthesisError(f"{tier} has no intervals")
    named = []
    previous_end = 0.0
    for k, (start, end, label) in enumerate(intervals, start=1):
        if start > previous_end + 1e-6:
            named.append(((previous_end, start, ""), f"{tier}: the time before intervals [{k}]"))
        named.append(((start, end, label), f"{tier}: intervals [{k}]"))
        previous_end = end
    return named
