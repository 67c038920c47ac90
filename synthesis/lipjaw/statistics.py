"""Sufficient statistics of the per-phoneme contextual Gaussian models.

Per pseudo-phoneme k the statistics hold the frame count n_k and the sums Σ y Ωᵀ, Σ Ω Ωᵀ and
Σ y yᵀ, with Ω_t = [θ_t; 1] and y_t = [x_t; Δx_t] the lip/jaw FAPs and their velocities
(FAPU/s; the velocities feed the trajectory generation of the ``mlpg`` smoother). Training
memory is O(K·d²) whatever the corpus size, and statistics of two corpora add up.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.phonemes import PHONEMES

STATISTICS_KEYS = ("counts", "y_omega", "omega_omega", "y_y")
CORPUS_FPS = 25.0
"""Frame rate of laughlab's corpora (the paper's 25 fps video)."""


def velocities(x: np.ndarray, fps: float) -> np.ndarray:
    """Δx: centred differences inside, one-sided at the ends, in units per second.

    Parameters
    ----------
    x : np.ndarray [shape=(T, d)]
    fps : float

    Returns
    -------
    np.ndarray [shape=(T, d)] (zeros if T < 2)
    """
    if x.shape[0] < 2:
        return np.zeros_like(x)
    return np.gradient(x, 1.0 / fps, axis=0)


def class_indices(labels: np.ndarray | Sequence[str], n_classes: int) -> np.ndarray:
    """Per-frame class indices [shape=(T,)] from indices or pseudo-phoneme labels."""
    array = np.asarray(labels)
    if array.dtype.kind in "US":
        lookup = {label: i for i, label in enumerate(PHONEMES)}
        unknown = sorted({str(v) for v in array if str(v) not in lookup})
        if unknown:
            raise SynthesisError(f"unknown pseudo-phoneme labels {unknown}")
        array = np.array([lookup[str(v)] for v in array], dtype=int)
    if array.size and (array.dtype.kind not in "iu" or array.min() < 0 or array.max() >= n_classes):
        raise SynthesisError(f"class indices must be integers in 0..{n_classes - 1}")
    return array.astype(int)


class CGMStatistics:
    """Accumulated Σ y Ωᵀ, Σ Ω Ωᵀ, Σ y yᵀ and frame counts, per pseudo-phoneme.

    Parameters
    ----------
    n_channels : int
        d, the lip/jaw channels (y has 2d entries: x then Δx).
    n_context : int
        c, the columns of θ (Ω has c + 1).
    n_classes : int
        K, the pseudo-phonemes (indices into :data:`~synthesis.PHONEMES`).

    Attributes
    ----------
    counts : np.ndarray [shape=(K,)]
    y_omega : np.ndarray [shape=(K, 2d, c + 1)]
    omega_omega : np.ndarray [shape=(K, c + 1, c + 1)]
    y_y : np.ndarray [shape=(K, 2d, 2d)]
    """

    def __init__(self, n_channels: int, n_context: int, n_classes: int = len(PHONEMES)) -> None:
        if n_channels < 1 or n_context < 0 or n_classes < 1:
            raise SynthesisError(
                f"statistics need d >= 1, c >= 0, K >= 1 (got {n_channels}, {n_context}, "
                f"{n_classes})"
            )
        size, omega = 2 * n_channels, n_context + 1
        self.counts = np.zeros(n_classes)
        self.y_omega = np.zeros((n_classes, size, omega))
        self.omega_omega = np.zeros((n_classes, omega, omega))
        self.y_y = np.zeros((n_classes, size, size))

    @property
    def n_channels(self) -> int:
        return self.y_omega.shape[1] // 2

    @property
    def n_context(self) -> int:
        return self.y_omega.shape[2] - 1

    @property
    def n_classes(self) -> int:
        return self.counts.size

    def add(
        self,
        x: np.ndarray,
        theta: np.ndarray,
        labels: np.ndarray | Sequence[str],
        *,
        fps: float = CORPUS_FPS,
    ) -> CGMStatistics:
        """Add one contiguous stretch of frames (an episode); returns ``self``.

        Parameters
        ----------
        x : np.ndarray [shape=(T, d)]
            Lip/jaw FAPs (FAPU), frame i at time i / fps.
        theta : np.ndarray [shape=(T, c)]
        labels : np.ndarray [shape=(T,)]
            Class index (or pseudo-phoneme label) of each frame.
        fps : float
            Frame rate of ``x``, for the velocities (default: the 25 fps of laughlab's corpora).
        """
        x, theta = np.asarray(x, dtype=float), np.asarray(theta, dtype=float)
        classes = class_indices(labels, self.n_classes)
        expected = (x.shape[0], self.n_context)
        if x.ndim != 2 or x.shape[1] != self.n_channels:
            raise SynthesisError(f"x must have shape (T, {self.n_channels}), got {x.shape}")
        if theta.shape != expected or classes.shape != (x.shape[0],):
            raise SynthesisError(
                f"theta {theta.shape} and labels {classes.shape} must match x's {x.shape[0]} frames"
            )
        if not (np.isfinite(x).all() and np.isfinite(theta).all()):
            raise SynthesisError("x and theta must be finite")
        y = np.hstack([x, velocities(x, fps)])
        omega = np.hstack([theta, np.ones((x.shape[0], 1))])
        for k in np.unique(classes):
            rows = classes == k
            y_k, omega_k = y[rows], omega[rows]
            self.counts[k] += rows.sum()
            self.y_omega[k] += y_k.T @ omega_k
            self.omega_omega[k] += omega_k.T @ omega_k
            self.y_y[k] += y_k.T @ y_k
        return self

    def merge(self, other: CGMStatistics) -> CGMStatistics:
        """A new object holding the sums of ``self`` and ``other`` (same shapes)."""
        if self.y_omega.shape != other.y_omega.shape or self.n_classes != other.n_classes:
            raise SynthesisError(
                f"cannot merge statistics of shapes {self.y_omega.shape} and {other.y_omega.shape}"
            )
        merged = CGMStatistics(self.n_channels, self.n_context, self.n_classes)
        for key in STATISTICS_KEYS:
            setattr(merged, key, getattr(self, key) + getattr(other, key))
        return merged

    def pooled(
        self, classes: Sequence[int] | None = None
    ) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """Sums over ``classes`` (all if None): (n, Σ y Ωᵀ, Σ Ω Ωᵀ, Σ y yᵀ)."""
        index = slice(None) if classes is None else list(classes)
        return (
            float(self.counts[index].sum()),
            self.y_omega[index].sum(axis=0),
            self.omega_omega[index].sum(axis=0),
            self.y_y[index].sum(axis=0),
        )

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays (for an ``.npz``), keys :data:`STATISTICS_KEYS`."""
        return {key: getattr(self, key).copy() for key in STATISTICS_KEYS}

    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray]) -> CGMStatistics:
        """Inverse of :meth:`to_arrays`; checks that the shapes agree."""
        missing = [key for key in STATISTICS_KEYS if key not in arrays]
        if missing:
            raise SynthesisError(f"statistics lack arrays {missing}")
        y_omega = np.asarray(arrays["y_omega"], dtype=float)
        if y_omega.ndim != 3 or y_omega.shape[1] % 2:
            raise SynthesisError(f"y_omega must have shape (K, 2d, c + 1), got {y_omega.shape}")
        n_classes, size, omega = y_omega.shape
        stats = cls(size // 2, omega - 1, n_classes)
        for key in STATISTICS_KEYS:
            value = np.asarray(arrays[key], dtype=float)
            if value.shape != getattr(stats, key).shape:
                raise SynthesisError(
                    f"statistics array {key!r} has shape {value.shape}, "
                    f"expected {getattr(stats, key).shape}"
                )
            setattr(stats, key, value.copy())
        return stats
