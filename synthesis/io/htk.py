"""HTK label files (``.lab``): one segment per line, ``start end label``, times in 100 ns units.

.. code-block:: text

    0 1500000 a
    1500000 3500000 silence

Fields after the label (HTK's optional score and auxiliary labels) are ignored; blank lines are
skipped. Multi-level files (``///`` separators) and lines without times are refused. The format
holds no prosody: give a recording with ``wav=``. Times are written as whole 100 ns units, so a
written boundary is within 50 ns of the request's.
"""

from __future__ import annotations

from pathlib import Path

from synthesis.errors import SynthesisError
from synthesis.io._common import RequestParts, parse_number, quote, read_text, rounded_boundaries
from synthesis.model import LaughRequest

HTK_UNITS_PER_SECOND = 10_000_000
"""HTK times count 100 ns units."""


def read(path: Path) -> RequestParts:
    """Read an HTK ``.lab`` laugh segmentation (errors are not yet prefixed with ``path``)."""
    return parse(read_text(path))


def parse(text: str) -> RequestParts:
    """Parse the text of an HTK label file."""
    intervals: list[tuple[float, float, str]] = []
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
        start = parse_number(fields[0], what=f"line {number}: start time")
        end = parse_number(fields[1], what=f"line {number}: end time")
        intervals.append((start / HTK_UNITS_PER_SECOND, end / HTK_UNITS_PER_SECOND, fields[2]))
    if not intervals:
        raise SynthesisError("no segments (the file holds only blank lines)")
    # from_intervals checks that the segments tile time; its errors name segment, times, label.
    return RequestParts(LaughRequest.from_intervals(intervals, tolerance=1e-6).phonemes)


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
