"""HTK label files (``.lab``): one segment per line, ``start end label``, times in 100 ns units.

.. code-block:: text

    0 1500000 a
    1500000 3500000 silence

Fields after the label (HTK's optional score and auxiliary labels) are ignored; blank lines are
skipped. Multi-level files (``///`` separators) and lines without times are refused. Some tools
write the times in seconds (``0 0.3125 sil``): a file whose times are not all whole numbers is
read in seconds, and a file of whole numbers that would last under a millisecond in 100 ns units
is refused as ambiguous. Errors name the file's line. The format holds no prosody: give a
recording with ``wav=``. Times are written as whole 100 ns units, so a written boundary is
within 50 ns of the request's.
"""

from __future__ import annotations

import re
from pathlib import Path

from synthesis.errors import SynthesisError
from synthesis.io._common import RequestParts, parse_number, quote, read_text, rounded_boundaries
from synthesis.model import LaughRequest

HTK_UNITS_PER_SECOND = 10_000_000
"""HTK times count 100 ns units."""

SHORTEST_IN_HTK_UNITS = 1e-3
"""Seconds below which a file of whole-number times is taken to be in seconds by mistake."""

_WHOLE = re.compile(r"[+-]?[0-9]+")


def read(path: Path) -> RequestParts:
    """Read an HTK ``.lab`` laugh segmentation (errors are not yet prefixed with ``path``)."""
    return parse(read_text(path))


def parse(text: str) -> RequestParts:
    """Parse the text of an HTK label file."""
    rows: list[tuple[str, str, str, int]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "///":
            raise SynthesisError(f"line {number}: multi-level label files are not supported")
        if len(fields) < 3:
            raise SynthesisError(
                f"line {number}: expected 'start end label', got {len(fields)} field(s) "
                f"({quote(line.strip())})"
            )
        rows.append((fields[0], fields[1], fields[2], number))
    if not rows:
        raise SynthesisError("no segments (the file holds only blank lines)")
    in_seconds = not all(_WHOLE.fullmatch(t) for start, end, _, _ in rows for t in (start, end))
    scale = 1.0 if in_seconds else 1.0 / HTK_UNITS_PER_SECOND
    intervals = [
        (
            parse_number(start, what=f"line {number}: start time") * scale,
            parse_number(end, what=f"line {number}: end time") * scale,
            label,
        )
        for start, end, label, number in rows
    ]
    last_end = intervals[-1][1]
    if not in_seconds and 0 < last_end < SHORTEST_IN_HTK_UNITS:
        raise SynthesisError(
            f"the times are whole numbers ending at {rows[-1][1]}, {last_end * 1e6:.1f} µs in "
            "HTK's 100 ns units: write 100 ns units, or seconds with a decimal point (0.0)"
        )
    names = [f"line {number}" for _, _, _, number in rows]
    # from_intervals checks that the segments tile time; its errors name line, times, label.
    request = LaughRequest.from_intervals(intervals, tolerance=1e-6, names=names)
    return RequestParts(request.phonemes)


def write(request: LaughRequest, path: Path) -> None:
    """Write the segments of ``request`` as an HTK label file (prosody is not written)."""
    path.write_text(format_request(request), encoding="utf-8")


def format_request(request: LaughRequest) -> str:
    """The text of ``request``'s segments in HTK ``.lab`` form."""
    ticks = rounded_boundaries(request.boundaries, HTK_UNITS_PER_SECOND)
    lines = [
        f"{start} {end} {label}"
        for start, end, label in zip(ticks[:-1], ticks[1:], request.labels, strict=True)
    ]
    return "\n".join(lines) + "\n"
