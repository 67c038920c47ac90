"""Reading a :class:`~synthesis.lipjaw.LipJawModel` back from plain arrays, with checks.

A model file may come from another laughlab version or be damaged: every array is checked for
presence, shape and finiteness before the model is built, so a bad file fails here with a clear
message rather than later with NaN motion.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.lipjaw.context import ContextKind, check_context, context_size
from synthesis.phonemes import PHONEMES

FORMAT_VERSION = 1
"""Version of the lip/jaw section of a model file."""


@dataclass(frozen=True, slots=True)
class LipJawArrays:
    """A lip/jaw model's hyperparameters and learned arrays, checked (keys without the ``_``)."""

    context: ContextKind
    ridge: float
    prior_frames: float
    boundary_seconds: float
    learned: dict[str, np.ndarray]


def _scalar(arrays: Mapping[str, np.ndarray], key: str) -> float:
    value = np.asarray(arrays[key])
    if value.shape != () or value.dtype.kind not in "iuf" or not np.isfinite(value):
        raise SynthesisError(f"lip/jaw array {key!r} must be a finite number ({value!r})")
    return float(value)


def _expected_shapes(c: int) -> dict[str, tuple[int, ...]]:
    k, d = len(PHONEMES), len(LIP_JAW_CHANNELS)
    return {
        "W": (k, d, c),
        "mu": (k, d),
        "sigma": (k, d, d),
        "counts": (k,),
        "pooled": (2, d, c + 1),
        "prior_weight": (k,),
        "delta_W": (k, d, c),
        "delta_mu": (k, d),
        "delta_sigma": (k, d),
    }


def _check_names(arrays: Mapping[str, np.ndarray]) -> None:
    for key, expected in (("phonemes", PHONEMES), ("channels", LIP_JAW_CHANNELS)):
        names = tuple(str(v) for v in np.asarray(arrays[key]).ravel())
        if names != expected:
            raise SynthesisError(f"lip/jaw {key} differ from laughlab's ({names[:3]}...)")


def checked_arrays(arrays: Mapping[str, np.ndarray]) -> LipJawArrays:
    """The arrays of :meth:`LipJawModel.to_arrays`, each checked for presence, shape, finiteness."""
    required = [*_expected_shapes(0), "version", "context", "ridge", "prior_frames"]
    missing = [key for key in [*required, "boundary_seconds", "phonemes", "channels"]
               if key not in arrays]  # fmt: skip
    if missing:
        raise SynthesisError(f"lip/jaw model lacks arrays {missing}")
    version = _scalar(arrays, "version")
    if version != FORMAT_VERSION:
        raise SynthesisError(
            f"lip/jaw model version {version:g} is not supported (laughlab reads {FORMAT_VERSION})"
        )
    context = check_context(str(np.asarray(arrays["context"])))
    _check_names(arrays)
    learned = {}
    for key, shape in _expected_shapes(context_size(context)).items():
        value = np.asarray(arrays[key])
        if value.shape != shape or value.dtype.kind != "f":
            raise SynthesisError(
                f"lip/jaw array {key!r} has shape {value.shape} ({value.dtype}), expected {shape}"
            )
        if not np.isfinite(value).all():
            raise SynthesisError(f"lip/jaw array {key!r} holds non-finite values")
        learned[key] = value.astype(float).copy()
    variances = np.diagonal(learned["sigma"], axis1=1, axis2=2)
    if (variances <= 0).any() or (learned["delta_sigma"] <= 0).any():
        raise SynthesisError("lip/jaw model has a non-positive variance")
    return LipJawArrays(
        context=context,
        ridge=_scalar(arrays, "ridge"),
        prior_frames=_scalar(arrays, "prior_frames"),
        boundary_seconds=_scalar(arrays, "boundary_seconds"),
        learned=learned,
    )
