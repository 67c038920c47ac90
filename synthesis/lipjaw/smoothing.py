"""Smoothing of the per-frame CGM means: cross-fades at phoneme boundaries, and MLPG.

``boundary``
    Each frame's mean is its phoneme's μ(θ_t); within ``boundary_seconds`` of a boundary it is a
    raised-cosine blend of the two neighbouring phonemes' μ(θ_t) (half each at the boundary), so
    the mouth never jumps between classes. The blend is computed in continuous time, so it looks
    the same at any frame rate.
``articulatory``
    Each frame's mean is its own phoneme's μ(θ_t), switching classes at the boundary; the lips
    and jaw then follow these targets through critically damped second-order dynamics run
    forward and backward in time (:func:`critically_damped`, time constant
    :data:`ARTICULATOR_SECONDS`), as articulators do: continuous, coarticulated both ways, no
    overshoot, no lag behind the sound.
``mlpg``
    Maximum-likelihood parameter generation (Tokuda et al. 2000): the trajectory c maximising
    N(c; μ_x, Σ_x) N(D c; μ_Δ, Σ_Δ) over the whole laugh, with D the velocity window and
    diagonal covariances, i.e. per channel (Pₓ + Dᵀ P_Δ D) c = Pₓ μ_x + Dᵀ P_Δ μ_Δ. The matrix
    is symmetric positive definite with two bands: ``scipy.linalg.solveh_banded`` solves each
    channel in O(T).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solveh_banded

from synthesis.compiled import compiled
from synthesis.model import LaughRequest

ARTICULATOR_SECONDS = 0.015
"""Time constant of the ``articulatory`` smoother, chosen by held-out error and smoothness on the
simulated corpus (docs/lip-jaw-model.md, section 4)."""


@dataclass(frozen=True, slots=True)
class FrameClasses:
    """Each frame's phoneme class, a neighbour class and the neighbour's blend weight.

    Attributes
    ----------
    own : np.ndarray [shape=(T,)]
    neighbour : np.ndarray [shape=(T,)]
    weight : np.ndarray [shape=(T,)]
        In [0, 0.5]: 0 away from boundaries, 0.5 on a boundary.
    """

    own: np.ndarray
    neighbour: np.ndarray
    weight: np.ndarray


def frame_classes(
    request: LaughRequest, times: np.ndarray, class_of: dict[str, int], *, boundary_seconds: float
) -> FrameClasses:
    """Classes of the frames at ``times`` and their cross-fade toward the nearest boundary."""
    bounds = request.boundaries
    classes = np.array([class_of[label] for label in request.labels])
    segment = np.clip(np.searchsorted(bounds, times, side="right") - 1, 0, len(classes) - 1)
    own = classes[segment]
    if len(classes) == 1 or boundary_seconds <= 0:
        return FrameClasses(own, own, np.zeros(times.size))
    durations = np.diff(bounds)
    # The half-width at inner boundary j (between segments j - 1 and j).
    half = np.minimum(boundary_seconds, 0.5 * np.minimum(durations[:-1], durations[1:]))
    start, end = bounds[segment], bounds[segment + 1]
    to_start, to_end = times - start, end - times
    use_start = (to_start <= to_end) & (segment > 0)
    use_end = ~use_start & (segment < len(classes) - 1)
    boundary = np.where(use_start, segment - 1, segment)  # index into half (inner boundaries)
    boundary = np.clip(boundary, 0, len(half) - 1)
    width = half[boundary]
    distance = np.where(use_start, to_start, to_end)
    near = (use_start | use_end) & (distance < width)
    weight = np.where(
        near, 0.5 - 0.5 * np.sin(0.5 * np.pi * distance / np.maximum(width, 1e-12)), 0
    )
    neighbour_segment = np.clip(np.where(use_start, segment - 1, segment + 1), 0, len(classes) - 1)
    neighbour = np.where(near, classes[neighbour_segment], own)
    return FrameClasses(own, neighbour, weight)


def blend(per_class: np.ndarray, frames: FrameClasses) -> np.ndarray:
    """Per-frame values [shape=(T, ...)] cross-faded between own and neighbour class.

    ``per_class`` holds, per frame, the value under each class [shape=(T, K, ...)] — or, to
    save work, callers pass a function's values for ``own`` and ``neighbour`` stacked on axis 1.
    """
    weight = frames.weight.reshape((-1,) + (1,) * (per_class.ndim - 2))
    return (1.0 - weight) * per_class[:, 0] + weight * per_class[:, 1]


def _transpose_velocity(values: np.ndarray, fps: float) -> np.ndarray:
    """Dᵀ v for the velocity window D of :func:`~synthesis.lipjaw.statistics.velocities`."""
    h, f = 0.5 * fps, fps
    out = np.zeros_like(values)
    out[:-2] -= h * values[1:-1]
    out[2:] += h * values[1:-1]
    out[0] -= f * values[0]
    out[1] += f * values[0]
    out[-2] -= f * values[-1]
    out[-1] += f * values[-1]
    return out


def _normal_bands(precision: np.ndarray, fps: float) -> np.ndarray:
    """Dᵀ diag(p) D in ``solveh_banded``'s upper form, per channel [shape=(d, 3, T)].

    Row t of D is (c[t+1] - c[t-1]) fps / 2 inside and a one-sided difference at the ends,
    so the product has a main diagonal, a first (end rows only) and a second diagonal.
    """
    n, d = precision.shape
    h2, f2 = (0.5 * fps) ** 2, fps**2
    bands = np.zeros((d, 3, n))
    inner = precision[1:-1].T
    bands[:, 2, :-2] += h2 * inner
    bands[:, 2, 2:] += h2 * inner
    bands[:, 0, 2:] -= h2 * inner
    for row, (i, j) in ((0, (0, 1)), (n - 1, (n - 2, n - 1))):
        bands[:, 2, i] += f2 * precision[row]
        bands[:, 2, j] += f2 * precision[row]
        bands[:, 1, j] -= f2 * precision[row]
    return bands


def mlpg(
    static_mean: np.ndarray,
    static_precision: np.ndarray,
    delta_mean: np.ndarray,
    delta_precision: np.ndarray,
    *,
    fps: float,
) -> np.ndarray:
    """The maximum-likelihood trajectory under static and velocity Gaussians.

    Parameters
    ----------
    static_mean, static_precision : np.ndarray [shape=(T, d)]
        μ_x and 1/σ²_x per frame and channel (FAPU, 1/FAPU²).
    delta_mean, delta_precision : np.ndarray [shape=(T, d)]
        μ_Δ and 1/σ²_Δ of the velocity (FAPU/s, s²/FAPU²).
    fps : float

    Returns
    -------
    np.ndarray [shape=(T, d)]
    """
    n, d = static_mean.shape
    if n < 3:
        return static_mean.copy()
    bands = _normal_bands(delta_precision, fps)
    bands[:, 2] += static_precision.T
    rhs = static_precision * static_mean + _transpose_velocity(delta_precision * delta_mean, fps)
    out = np.empty_like(static_mean)
    for channel in range(d):
        out[:, channel] = solveh_banded(bands[channel], rhs[:, channel], check_finite=False)
    return out


def critically_damped(values: np.ndarray, fps: float, seconds: float) -> np.ndarray:
    """``values`` [shape=(T, d)] followed by critically damped dynamics, in zero phase.

    A critically damped second-order system is two identical first-order lags in cascade,
    ``x_t = α x_{t-1} + (1 − α) u_t`` with α = exp(−1 / (τ fps)), τ = ``seconds``; it is run
    forward and then backward (no lag), starting and ending at rest on the first and last
    values. A step's response is continuous and monotone: no overshoot.

    This is ``scipy.signal.filtfilt`` with ``padtype="constant"`` (the same operations in
    the same order, as a compiled loop: a tenth of its time on a laugh's 22 channels).
    """
    if values.shape[0] < 2 or seconds <= 0:
        return values.copy()
    alpha = float(np.exp(-1.0 / (seconds * fps)))
    pad = min(values.shape[0] - 1, int(np.ceil(8 * seconds * fps)))
    out = np.empty(values.shape)
    source = np.asarray(values, dtype=np.float64)
    compiled(filtfilt_loop)(source, _cascade(alpha), pad, out)
    return out


@functools.lru_cache(maxsize=32)
def _cascade(alpha: float) -> tuple[float, float, float, float, float, float, float]:
    """``b0, b1, b2, a1, a2`` of the two lags' filter (b padded to a's length, as lfilter
    does) and the steady state of its step response (``scipy.signal.lfilter_zi``)."""
    from scipy.signal import lfilter_zi

    b0, a1, a2 = (1.0 - alpha) ** 2, -2.0 * alpha, alpha**2
    zi = lfilter_zi([b0, 0.0, 0.0], [1.0, a1, a2])
    return b0, 0.0, 0.0, a1, a2, float(zi[0]), float(zi[1])


def filtfilt_loop(
    values: np.ndarray,
    filter_: tuple[float, float, float, float, float, float, float],
    pad: int,
    out: np.ndarray,
) -> None:
    """Each column of ``values`` [shape=(T, d)] extended by ``pad`` copies of its end values,
    filtered forward then backward by the second-order filter ``filter_`` (see
    :func:`_cascade`) from its steady state, into ``out``: lfilter's transposed direct form
    II, operation for operation."""
    b0, b1, b2, a1, a2, zi0, zi1 = filter_
    frames, length = values.shape[0], values.shape[0] + 2 * pad
    y = np.empty(length)
    for channel in range(values.shape[1]):
        x0 = values[0, channel]
        z0, z1 = zi0 * x0, zi1 * x0
        for n in range(length):
            x = values[min(max(n - pad, 0), frames - 1), channel]
            yn = z0 + b0 * x
            z0 = z1 + x * b1 - yn * a1
            z1 = x * b2 - yn * a2
            y[n] = yn
        y0 = y[length - 1]
        z0, z1 = zi0 * y0, zi1 * y0
        for n in range(length - 1, -1, -1):
            x = y[n]
            yn = z0 + b0 * x
            z0 = z1 + x * b1 - yn * a1
            z1 = x * b2 - yn * a2
            y[n] = yn
        for n in range(frames):
            out[n, channel] = y[n + pad]
