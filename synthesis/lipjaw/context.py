"""The prosodic context θ_t that drives the lip and jaw models.

Several candidate contexts are defined so that they can be compared on held-out data
(``docs/lip-jaw-model.md``); ``"prosody"`` — energy level, voicing and interpolated log-F0 —
won that comparison and is the default.
"""

from __future__ import annotations

from typing import Final, Literal, get_args

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.model import Prosody

ContextKind = Literal[
    "none", "energy", "energy_bins", "energy_voicing", "prosody", "prosody_deltas"
]
CONTEXT_KINDS: Final[tuple[ContextKind, ...]] = get_args(ContextKind)
DEFAULT_CONTEXT: Final = "prosody"

ENERGY_FLOOR: Final = 1e-4
"""RMS energy mapped to level 0 (about the noise floor of a quiet recording)."""
ENERGY_TOP: Final = 5e-2
"""RMS energy mapped to level 1 (a loud laugh call)."""
PITCH_REFERENCE_HZ: Final = 300.0
"""Log-F0 is in octaves relative to this (a typical laughter F0)."""
ENERGY_BIN_EDGES: Final = (0.35, 0.65)
"""Level thresholds of the ``energy_bins`` context: quiet, medium and loud frames."""
DELTA_SECONDS: Final = 0.04
"""Half-width of the regression window of the ``prosody_deltas`` context."""


def context_size(kind: ContextKind) -> int:
    """Number of columns c of the context ``kind``."""
    return {
        "none": 0,
        "energy": 1,
        "energy_bins": 2,
        "energy_voicing": 2,
        "prosody": 3,
        "prosody_deltas": 5,
    }[kind]


def check_context(kind: str) -> ContextKind:
    """``kind`` if it names a context, else :class:`SynthesisError` quoting it."""
    if kind not in CONTEXT_KINDS:
        raise SynthesisError(
            f"unknown context {kind!r}; expected one of {', '.join(CONTEXT_KINDS)}"
        )
    return kind


def prosody_tracks(prosody: Prosody) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Energy level, voicing and interpolated log-F0 at the prosody's own frames.

    Returns three arrays [shape=(N,)]: level (log energy mapped so :data:`ENERGY_FLOOR` → 0 and
    :data:`ENERGY_TOP` → 1, not clipped above), voicing (1 voiced, 0 not) and log-F0 in octaves
    relative to :data:`PITCH_REFERENCE_HZ`, linearly interpolated through unvoiced frames and
    held at the ends (0 if no frame is voiced).
    """
    level = np.log(np.maximum(prosody.energy, ENERGY_FLOOR) / ENERGY_FLOOR)
    level /= np.log(ENERGY_TOP / ENERGY_FLOOR)
    voiced = prosody.voiced
    octaves = np.zeros(prosody.n_frames)
    if voiced.any():
        frames = np.arange(prosody.n_frames)
        octaves = np.interp(
            frames, frames[voiced], np.log2(prosody.pitch[voiced] / PITCH_REFERENCE_HZ)
        )
    return level, voiced.astype(float), octaves


def _slope(values: np.ndarray, rate: float) -> np.ndarray:
    """Regression slope over ±DELTA_SECONDS (per 0.1 s, so its scale is near the level's)."""
    half = max(1, round(DELTA_SECONDS * rate))
    offsets = np.arange(-half, half + 1)
    padded = np.pad(values, half, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, offsets.size)
    return (windows @ offsets) / float(offsets @ offsets) * rate * 0.1


def context_features(
    prosody: Prosody, times: np.ndarray, *, kind: ContextKind = DEFAULT_CONTEXT
) -> np.ndarray:
    """The context θ at ``times`` (seconds) from ``prosody``.

    Prosody frame ``i`` describes time ``i / rate``; values between frames are interpolated
    linearly, and times past either end take the end frame's value.

    Parameters
    ----------
    prosody : Prosody
    times : np.ndarray [shape=(T,)]
    kind : {"none", "energy", "energy_bins", "energy_voicing", "prosody", "prosody_deltas"}
        ``prosody`` (the default): level, voicing (share of voiced frames around t, in [0, 1]),
        log-F0. ``prosody_deltas`` adds the slopes of level and log-F0. ``energy_bins`` holds
        two indicators (level above each of :data:`ENERGY_BIN_EDGES`), the discrete intensity
        levels of a threshold model. ``none`` has no column (a per-phoneme mean).

    Returns
    -------
    np.ndarray [shape=(T, c)]
    """
    times = np.asarray(times, dtype=float)
    if times.ndim != 1:
        raise SynthesisError(f"times must be one-dimensional, got shape {times.shape}")
    kind = check_context(kind)
    if kind == "none":
        return np.zeros((times.size, 0))
    if prosody.n_frames == 0:
        raise SynthesisError("prosody has no frames to take a context from")
    level, voicing, octaves = prosody_tracks(prosody)
    columns = {"energy": [level], "energy_bins": [level], "energy_voicing": [level, voicing]}.get(
        kind, [level, voicing, octaves]
    )
    if kind == "prosody_deltas":
        columns += [_slope(level, prosody.rate), _slope(octaves, prosody.rate)]
    frame_times = np.arange(prosody.n_frames) / prosody.rate
    theta = np.column_stack([np.interp(times, frame_times, c) for c in columns])
    if kind == "energy_bins":
        theta = (theta >= np.array(ENERGY_BIN_EDGES)).astype(float)
    return theta
