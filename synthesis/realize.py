"""The laughter realizer: one laugh request → one multimodal :class:`~synthesis.Animation`.

It runs the paper's three modules and lays them on one clock (frame i shows t = i / fps, the
same t = 0 as the laugh's sound from :func:`synthesis.voice.synthesize_laugh`):

1. lips and jaw from the contextual Gaussian models, driven by the request's prosody;
2. head and eyebrows by concatenating corpus segments (Viterbi or the paper's greedy choice);
3. torso and shoulders by PD control from the synthesized head pitch, with Perlin noise;

then adds what the corpus cannot hold — the Duchenne display of laughter (lip corners pulled,
cheeks raised, eyes squinted: AU12 + AU6, :func:`duchenne_face`), which grows with intensity
and, above 0.6, closes the eyes and lowers the brows into a frown — and the idle motion
(blinks, breathing) that keeps the agent alive. A request without prosody gets the voice's
natural contour, so lips follow the sound.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import channel_unit
from synthesis.idle import IdleMotion
from synthesis.model import Animation, LaughRequest

Selection = Literal["viterbi", "greedy"]
Smoother = Literal["boundary", "mlpg"]

DUCHENNE_CHANNELS = (
    "raise_l_cornerlip",
    "raise_r_cornerlip",
    "raise_l_cornerlip_o",
    "raise_r_cornerlip_o",
    "stretch_l_cornerlip",
    "stretch_r_cornerlip",
    "stretch_l_cornerlip_o",
    "stretch_r_cornerlip_o",
    "lift_l_cheek",
    "lift_r_cheek",
    "close_b_l_eyelid",
    "close_b_r_eyelid",
    "close_t_l_eyelid",
    "close_t_r_eyelid",
    "squeeze_l_eyebrow",
    "squeeze_r_eyebrow",
    "raise_l_i_eyebrow",
    "raise_r_i_eyebrow",
)
CORNER_RAISE, CORNER_STRETCH = 140.0, 60.0
"""Lip-corner pull (AU12) held through a laugh of intensity 1, on top of the lips' own motion:
MNS- and MW-FAPU (the open jaw of a call pulls the corners down; the smile stays)."""
CHEEK_LIFT = 220.0
"""Cheek raise (ENS-FAPU) of a laugh of intensity 1 at full activation (AU6)."""
LOWER_LID_SQUINT = 330.0
"""Lower-lid raise (IRISD-FAPU) at intensity 1: the eye squint of AU6."""
EYE_CLOSING = 520.0
"""Upper-lid closure (IRISD-FAPU) reached at intensity 1: eyes half closed in strong laughs."""
FROWN_SQUEEZE, FROWN_LOWER = 45.0, -55.0
"""Brow squeeze (ES-FAPU) and inner-brow lowering (ENS-FAPU) at intensity 1 (AU4)."""
FROWN_FROM = 0.6
"""Intensity above which eyes close and brows frown (Niewiadomski & Pelachaud 2012)."""
ONSET_S, OFFSET_S = 0.25, 0.6
IDLE_AMPLITUDE = 0.5
"""Breathing and idle head motion under a laugh (blinks stay whole)."""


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


def with_prosody(request: LaughRequest) -> LaughRequest:
    """``request`` carrying the prosody the voice will render (its natural contour if none)."""
    if request.prosody is not None:
        return request
    from synthesis.voice import natural_prosody

    prosody = natural_prosody(request.phonemes, intensity=request.intensity)
    return LaughRequest(request.phonemes, prosody=prosody, intensity=request.intensity)


def activation(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """How much the face is 'in the laugh' at ``times``, in [0, 1] [shape=(T,)].

    A slow envelope over the whole laugh (raised-cosine onset, slower offset), lifted by the
    loudness of the calls so that cheeks and eyes pulse a little with them.
    """
    duration = request.duration
    rise = np.clip(times / ONSET_S, 0.0, 1.0)
    fall = np.clip((duration - times) / OFFSET_S, 0.0, 1.0)
    envelope = np.sin(0.5 * np.pi * np.minimum(rise, fall)) ** 2
    loudness = np.zeros_like(times)
    if request.prosody is not None and request.prosody.n_frames:
        prosody = request.prosody
        level = np.log(np.maximum(prosody.energy, 1e-4) / 1e-4) / np.log(5e-2 / 1e-4)
        kernel = np.hanning(15) / np.hanning(15).sum()
        smooth = np.convolve(np.clip(level, 0.0, 1.0), kernel, mode="same")
        loudness = np.interp(times, np.arange(prosody.n_frames) / prosody.rate, smooth)
    return envelope * (0.75 + 0.25 * loudness)


def duchenne_face(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """Cheeks, eyelids and frown of the laughing face [shape=(T, len(DUCHENNE_CHANNELS))]."""
    a = activation(request, times) * request.intensity
    strong = max(0.0, request.intensity - FROWN_FROM) / (1.0 - FROWN_FROM)
    a_strong = activation(request, times) * strong
    columns = [
        *[CORNER_RAISE * a] * 4,
        *[CORNER_STRETCH * a] * 4,
        CHEEK_LIFT * a,
        CHEEK_LIFT * a,
        LOWER_LID_SQUINT * a,
        LOWER_LID_SQUINT * a,
        EYE_CLOSING * a_strong,
        EYE_CLOSING * a_strong,
        FROWN_SQUEEZE * a_strong,
        FROWN_SQUEEZE * a_strong,
        FROWN_LOWER * a_strong,
        FROWN_LOWER * a_strong,
    ]
    return np.column_stack(columns)


@dataclass(frozen=True, slots=True)
class Layout:
    """How layers of channels combine into one animation's columns.

    Channels of the same name add up (a smile on a laugh, idle head motion on the laugh's),
    except eyelid closures (``close_*``), which take the maximum and stop at 1024 (shut).
    Index arrays are prepared once, so combining a single live frame costs a few microseconds.
    """

    names: tuple[str, ...]
    added: tuple[tuple[np.ndarray, np.ndarray], ...]
    """Per layer, (its columns, their output columns) that add up."""
    maxed: tuple[tuple[np.ndarray, np.ndarray], ...]
    """Per layer, (its columns, their output columns) that take the maximum."""
    closures: np.ndarray
    """Output columns that are eyelid closures."""

    @classmethod
    def of(cls, layers: list[tuple[str, ...]]) -> Layout:
        order: dict[str, int] = {}
        for names in layers:
            for name in names:
                order.setdefault(name, len(order))
        added, maxed = [], []
        for names in layers:
            closing = np.array([n.startswith("close_") for n in names], dtype=bool)
            source = np.arange(len(names))
            target = np.array([order[n] for n in names], dtype=np.intp)
            added.append((source[~closing], target[~closing]))
            maxed.append((source[closing], target[closing]))
        closures = np.array([i for n, i in order.items() if n.startswith("close_")], dtype=np.intp)
        return cls(tuple(order), tuple(added), tuple(maxed), closures)

    def apply(self, layers: list[np.ndarray]) -> np.ndarray:
        """Combine layer values [each shape=(T, C_layer)] → [shape=(T, len(names))]."""
        out = np.zeros((layers[0].shape[0], len(self.names)))
        for values, (source, target) in zip(layers, self.added, strict=True):
            out[:, target] += values[:, source]
        for values, (source, target) in zip(layers, self.maxed, strict=True):
            if source.size:
                out[:, target] = np.maximum(out[:, target], values[:, source])
        if self.closures.size:
            out[:, self.closures] = np.minimum(out[:, self.closures], 1024.0)
        return out

    def animation(self, fps: float, layers: list[np.ndarray]) -> Animation:
        units = [channel_unit(n) for n in self.names]
        return Animation.from_names(fps, self.names, units, self.apply(layers))


def realize_with_report(
    request: LaughRequest,
    model: Any = None,
    *,
    fps: float = 25.0,
    selection: Selection = "viterbi",
    smoother: Smoother = "boundary",
    seed: int = 0,
    idle: bool = True,
) -> tuple[Animation, RealizeReport]:
    """Synthesize ``request`` and say how: see :func:`realize`."""
    from synthesis.body import torso_and_shoulders
    from synthesis.headbrow import synthesize_head_brow

    if selection not in ("viterbi", "greedy"):
        raise SynthesisError(f"selection={selection!r} must be 'viterbi' or 'greedy'")
    if not 1.0 <= fps <= 1000.0:
        raise SynthesisError(f"fps={fps!r} must be in 1..1000")
    model = load_model_or_default(None) if model is None else model
    timings: dict[str, float] = {}
    started = clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[name] = (now - clock) * 1000.0
        clock = now

    request = with_prosody(request)
    n_frames = round(request.duration * fps)
    times = np.arange(n_frames) / fps
    lap("prosody")
    lips = model.lipjaw.predict(request, fps=fps, smoother=smoother)
    lap("lip_jaw")
    head_brow, chosen = synthesize_head_brow(model.headbrow, request, fps=fps, method=selection)
    lap("head_brow")
    body = torso_and_shoulders(head_brow.column("head_pitch"), fps=fps, gains=model.body, seed=seed)
    lap("body")
    tracks = [lips, head_brow, body]
    layers = [(t.names, t.values) for t in tracks]
    layers.append((DUCHENNE_CHANNELS, duchenne_face(request, times)))
    if idle:
        motion = IdleMotion(seed, amplitude=IDLE_AMPLITUDE)
        layers.append((motion.channels, motion.sample(times)))
    layout = Layout.of([names for names, _ in layers])
    animation = layout.animation(fps, [values for _, values in layers])
    lap("combine")
    total = (time.perf_counter() - started) * 1000.0
    report = RealizeReport(selection, float(chosen.cost), n_frames, fps, total, timings)
    return animation, report


def realize(
    request: LaughRequest,
    model: Any = None,
    *,
    fps: float = 25.0,
    selection: Selection = "viterbi",
    smoother: Smoother = "boundary",
    seed: int = 0,
    idle: bool = True,
) -> Animation:
    """The full animation of a laugh: face FAPs, head rotation and body joints at ``fps``.

    Parameters
    ----------
    request : LaughRequest
    model : LaughModel or None
        A trained model (:func:`synthesis.bundle.load_model`); default: the shipped one.
    fps : float
    selection : {"viterbi", "greedy"}
        Exact minimum of the paper's eq. 4, or its greedy real-time approximation.
    smoother : {"boundary", "mlpg"}
    seed : int
        Seeds Perlin noise and idle motion.
    idle : bool
        Add blinks, breathing and small head motion.
    """
    animation, _ = realize_with_report(
        request, model, fps=fps, selection=selection, smoother=smoother, seed=seed, idle=idle
    )
    return animation


def load_model_or_default(path: str | Path | None) -> Any:
    """The model in ``path``, or the shipped default model when ``path`` is None."""
    from synthesis.bundle import default_model, load_model

    return default_model() if path is None else load_model(Path(path))
