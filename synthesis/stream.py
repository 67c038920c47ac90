"""The live form of the realizer: frames emitted one by one as the laugh's time advances.

:class:`LaughStream` does at its start only the prosody (the voice's contour if the request has
none) and the context θ of every frame (cheap). Head and eyebrow segments are chosen while the
laugh plays (:class:`~synthesis.headbrow.online.OnlineSelection`): a choice is committed once no
later phoneme can change the exact minimum of eq. 4 — the stream's look-ahead — and head/brow
frames are sampled as soon as their segments are final. Each frame is then computed when asked
for: the lip/jaw means of that frame, the body's PD step on that frame's head pitch, the Duchenne
face and idle motion at that time. Every frame equals the same frame of
:func:`synthesis.realize.realize` (tests check it to 1e-9), so a live agent and an exported file
show the same laugh.

The lip/jaw MLPG smoother solves for the whole trajectory at once and is offline only.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.idle import IdleMotion
from synthesis.model import LaughRequest
from synthesis.realize import (
    DUCHENNE_CHANNELS,
    IDLE_AMPLITUDE,
    Layout,
    Selection,
    duchenne_face,
    load_model_or_default,
    with_prosody,
)


class LaughStream:
    """Frames of one laugh at ``fps``, computed on demand.

    Parameters
    ----------
    request : LaughRequest
    model : LaughModel or None
        Default: the shipped model.
    fps : float
    selection : {"greedy", "viterbi"}
        ``greedy`` (the default, the paper's real-time choice) decides every segment at the
        start in about a millisecond, so no frame waits; ``viterbi`` gives the exact minimum of
        eq. 4 online, committing choices as the dynamic programme's survivors merge, at the cost
        of a longer first frame and forward steps spread over the frames.
    seed : int
    idle : bool

    Attributes
    ----------
    names : tuple of str
        The channel of each value of a frame (the offline animation's channel order).
    n_frames : int
    """

    def __init__(
        self,
        request: LaughRequest,
        model: Any = None,
        *,
        fps: float = 25.0,
        selection: Selection = "greedy",
        seed: int = 0,
        idle: bool = True,
    ) -> None:
        from synthesis.body import BodyController
        from synthesis.faps import LIP_JAW_CHANNELS, body_channels
        from synthesis.headbrow.library import HEAD_BROW_CHANNELS
        from synthesis.headbrow.online import OnlineSelection
        from synthesis.lipjaw.context import check_context, context_features
        from synthesis.lipjaw.smoothing import frame_classes
        from synthesis.phonemes import PHONEMES

        if not 1.0 <= fps <= 1000.0:
            raise SynthesisError(f"fps={fps!r} must be in 1..1000")
        self._model = load_model_or_default(None) if model is None else model
        self._request = with_prosody(request)
        self.fps = float(fps)
        self.n_frames = round(self._request.duration * self.fps)
        self._times = np.arange(self.n_frames) / self.fps
        lips = self._model.lipjaw
        assert self._request.prosody is not None
        self._theta = context_features(
            self._request.prosody, self._times, kind=check_context(lips.context)
        )
        class_of = {label: i for i, label in enumerate(PHONEMES)}
        self._frames = frame_classes(
            self._request, self._times, class_of, boundary_seconds=lips.boundary_seconds
        )
        self.selection = OnlineSelection(self._model.headbrow, self._request, method=selection)
        self._head_brow = np.empty((self.n_frames, len(HEAD_BROW_CHANNELS)))
        self._head_brow_ready = 0
        if selection == "greedy":
            # Greedy choices need only the past: make them all now (microseconds each), so
            # no frame waits for one.
            self.selection.index(len(self._request.phonemes) - 1)
        self._pitch = HEAD_BROW_CHANNELS.index("head_pitch")
        self._body = BodyController(fps=self.fps, gains=self._model.body, seed=seed)
        self._duchenne = duchenne_face(self._request, self._times)
        motion = IdleMotion(seed, amplitude=IDLE_AMPLITUDE) if idle else None
        # Idle motion is a pure function of time: all of it now costs less than a few frames.
        self._idle = None if motion is None else motion.sample(self._times)
        layers = [LIP_JAW_CHANNELS, HEAD_BROW_CHANNELS, body_channels(), DUCHENNE_CHANNELS]
        if motion is not None:
            layers.append(motion.channels)
        self._layout = Layout.of([tuple(names) for names in layers])
        self.names = self._layout.names
        self._next = 0

    @property
    def done(self) -> bool:
        return self._next >= self.n_frames

    @property
    def time(self) -> float:
        """Time (s) of the next frame."""
        return self._next / self.fps

    def next_frame(self) -> np.ndarray:
        """The values of the next frame [shape=(len(names),)], in :attr:`names` order."""
        i = self._next
        if i >= self.n_frames:
            raise SynthesisError(f"the laugh has only {self.n_frames} frames")
        self._next += 1
        window = slice(i, i + 1)
        frames = type(self._frames)(
            self._frames.own[window], self._frames.neighbour[window], self._frames.weight[window]
        )
        lips = self._model.lipjaw.means(self._theta[window], frames)
        self._sample_head_brow(i)
        head_brow = self._head_brow[window]
        body = self._body.step(head_brow[0, self._pitch])[None, :]
        layers = [lips, head_brow, body, self._duchenne[window]]
        if self._idle is not None:
            layers.append(self._idle[window])
        frame = self._layout.apply(layers)[0]
        self.selection.advance()
        return frame

    def _sample_head_brow(self, i: int) -> None:
        """Make head/brow frames up to ``i`` ready, choosing segments only as far as needed.

        A frame at t is final once every phoneme starting before t + smoothing_s / 2 has its
        segment: later joins cannot reach it.
        """
        from synthesis.headbrow.synthesize import DEFAULT_SMOOTHING_S, sample_selection

        selection, bounds = self.selection, self._request.boundaries
        half = DEFAULT_SMOOTHING_S / 2.0
        while self._head_brow_ready <= i:
            decided = selection.n_decided
            safe = np.inf if decided == len(bounds) - 1 else bounds[decided] - half
            if self._times[i] >= safe:
                selection.index(decided)
                continue
            stop = int(np.searchsorted(self._times, safe, side="left"))
            frames = slice(self._head_brow_ready, stop)
            self._head_brow[frames] = sample_selection(
                self._model.headbrow, self._request, selection.indices(), self._times[frames]
            )
            self._head_brow_ready = stop

    def frames_until(self, t: float) -> np.ndarray:
        """All frames due by time ``t`` (s) not yet emitted [shape=(n, len(names))]."""
        rows = []
        while not self.done and self.time <= t:
            rows.append(self.next_frame())
        return np.array(rows).reshape(-1, len(self.names))
