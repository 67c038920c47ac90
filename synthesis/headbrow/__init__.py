"""Head and eyebrow motion by concatenating real motion segments (the paper, section 4.2).

Public API: SegmentLibrary, build_library, HEAD_BROW_CHANNELS, FALLBACK, duration_cost,
continuity_cost, Selection, select_segments, DEFAULT_GAMMA, synthesize_head_brow,
render_selection, DEFAULT_SMOOTHING_S, MAX_STRETCH.
"""

from synthesis.headbrow.build import build_library
from synthesis.headbrow.costs import continuity_cost, duration_cost
from synthesis.headbrow.library import FALLBACK, HEAD_BROW_CHANNELS, SegmentLibrary
from synthesis.headbrow.select import DEFAULT_GAMMA, Selection, select_segments
from synthesis.headbrow.synthesize import (
    DEFAULT_SMOOTHING_S,
    MAX_STRETCH,
    render_selection,
    synthesize_head_brow,
)

__all__ = [
    "DEFAULT_GAMMA",
    "DEFAULT_SMOOTHING_S",
    "FALLBACK",
    "HEAD_BROW_CHANNELS",
    "MAX_STRETCH",
    "SegmentLibrary",
    "Selection",
    "build_library",
    "continuity_cost",
    "duration_cost",
    "render_selection",
    "select_segments",
    "synthesize_head_brow",
]
