"""The laughter realizer, offline: one laugh request → one multimodal :class:`~synthesis.Animation`.

It runs the paper's three modules and lays them on one clock (frame i shows t = i / fps, the
same t = 0 as the laugh's sound from :func:`synthesis.voice.synthesize_laugh`):

1. lips and jaw from the contextual Gaussian models, driven by the request's prosody;
2. head and eyebrows by concatenating corpus segments (Viterbi or the paper's greedy choice);
3. torso and shoulders by PD control from the synthesized head pitch, with Perlin noise;

then adds what the corpus cannot hold — the Duchenne display (:mod:`synthesis.layers`) — and
the idle motion (blinks, breathing) that keeps the agent alive. It is the live
:class:`~synthesis.stream.LaughStream` asked for every frame at once: one preparation, one
computation. A request without prosody gets the natural contour of ``seed``
(:func:`synthesis.voice.with_prosody`), the one the voice renders for the same seed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Literal

from synthesis.bundle import LaughModel
from synthesis.headbrow.select import scored_selection
from synthesis.lipjaw.model import DEFAULT_SMOOTHER, Smoother
from synthesis.model import Animation, LaughRequest
from synthesis.stream import LaughStream

SelectionMethod = Literal["viterbi", "greedy"]
"""How head/eyebrow segments are chosen (:data:`synthesis.stream.SELECTION_METHODS`)."""


@dataclass(frozen=True, slots=True)
class RealizeReport:
    """What ``laughlab synth --report`` prints: the selection, its eq. 4 cost, timings."""

    selection: str
    cost: float
    frames: int
    fps: float
    synth_ms: float
    timings_ms: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "selection": self.selection,
            "cost": self.cost,
            "frames": self.frames,
            "fps": self.fps,
            "synth_ms": round(self.synth_ms, 3),
            "timings_ms": {k: round(v, 3) for k, v in self.timings_ms.items()},
        }


def realize_with_report(
    request: LaughRequest,
    model: LaughModel,
    *,
    fps: float = 25.0,
    selection: SelectionMethod = "viterbi",
    smoother: Smoother = DEFAULT_SMOOTHER,
    seed: int = 0,
    idle: bool = True,
) -> tuple[Animation, RealizeReport]:
    """Synthesize ``request`` and say how: see :func:`realize`."""
    started = time.perf_counter()
    stream = LaughStream(
        request, model, fps=fps, selection=selection, smoother=smoother, seed=seed, idle=idle
    )
    prepared = time.perf_counter()
    values = stream.remaining()
    computed = time.perf_counter()
    animation = stream.layout.animation(stream.fps, values)
    chosen = scored_selection(
        model.headbrow,
        stream.request,
        tuple(stream.selection.indices().tolist()),
        method=selection,
    )
    finished = time.perf_counter()
    timings = {
        "prepare": (prepared - started) * 1000.0,
        "frames": (computed - prepared) * 1000.0,
        "combine": (finished - computed) * 1000.0,
    }
    total = (finished - started) * 1000.0
    report = RealizeReport(selection, chosen.cost, stream.n_frames, stream.fps, total, timings)
    return animation, report


def realize(
    request: LaughRequest,
    model: LaughModel,
    *,
    fps: float = 25.0,
    selection: SelectionMethod = "viterbi",
    smoother: Smoother = DEFAULT_SMOOTHER,
    seed: int = 0,
    idle: bool = True,
) -> Animation:
    """The full animation of a laugh: face FAPs, head rotation and body joints at ``fps``.

    Parameters
    ----------
    request : LaughRequest
    model : LaughModel
        A trained model (:func:`synthesis.bundle.load_model`).
    fps : float
    selection : {"viterbi", "greedy"}
        Exact minimum of the paper's eq. 4, or its greedy real-time approximation.
    smoother : {"articulatory", "boundary", "mlpg"}
    seed : int
        Seeds the natural contour of a request without prosody, Perlin noise and idle motion.
    idle : bool
        Add blinks, breathing and small head motion.
    """
    animation, _ = realize_with_report(
        request, model, fps=fps, selection=selection, smoother=smoother, seed=seed, idle=idle
    )
    return animation
