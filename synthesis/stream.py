"""The realizer: one laugh request → frames of the whole agent, live or all at once.

:class:`LaughStream` prepares a laugh once — the prosody (:func:`synthesis.voice.with_prosody`),
each frame's lip/jaw context θ and classes, the Duchenne face and idle motion (pure functions
of time, all cheap) — and then computes frames as the laugh's time advances:

1. lips and jaw: the whole laugh's trajectory, computed at the start (the articulatory
   smoother, the default, runs its dynamics forward and backward over the laugh, and MLPG
   solves for all of it; a fraction of a millisecond), or with ``smoother="boundary"`` the
   contextual Gaussian means of those frames;
2. head and eyebrows: segments are chosen while the laugh plays
   (:class:`~synthesis.headbrow.online.OnlineSelection`): a choice is committed once no later
   phoneme can change the minimum of eq. 4, and frames are sampled once their segments are
   final;
3. torso and shoulders: the PD controllers stepped on those frames' head pitch;

and over them what the corpus cannot hold (:mod:`synthesis.layers`, the Duchenne display, its
mouth following the lips of those frames; :mod:`synthesis.body.laughing`, the laughing body,
whose head lift the PD controllers follow too); then the layers are combined by one
:class:`~synthesis.layers.ChannelLayout`. Every layer but head/brows and body is combined for
the whole laugh when it is prepared; those two are added to the rows as their segments become
final, a frame with nothing due doing one bounded piece of that work ahead. With the greedy
choice (the live default) every choice is made when the laugh is prepared, so steps 2–3 run
then too, and a live frame is a copy of its row. The offline :func:`synthesis.realize.realize` is
this stream asked for all its frames at once, so a live agent and an exported file show the same
laugh by construction.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from synthesis.body import BodyController
from synthesis.body.controller import BODY_CHANNELS
from synthesis.body.laughing import LAUGHING_BODY_CHANNELS, PD_DISPLAY_GAIN, laughing_body
from synthesis.bundle import LaughModel
from synthesis.errors import SynthesisError
from synthesis.faps import LIP_JAW_CHANNELS
from synthesis.headbrow.library import HEAD_BROW_CHANNELS
from synthesis.headbrow.online import OnlineSelection
from synthesis.headbrow.synthesize import DEFAULT_SMOOTHING_S, HeadBrowSampler
from synthesis.idle import IdleMotion
from synthesis.layers import (
    DUCHENNE_CHANNELS,
    IDLE_AMPLITUDE,
    MOUTH_CHANNELS,
    ChannelLayout,
    activation,
    duchenne_face,
    duchenne_mouth,
)
from synthesis.lipjaw.model import DEFAULT_SMOOTHER, Smoother, check_smoother
from synthesis.model import LaughRequest, check_fps, check_seed
from synthesis.voice.contour import with_prosody

SELECTION_METHODS = ("viterbi", "greedy")

HEAD_BROW_LAYER, BODY_LAYER = 2, 3
"""The layers added to a stream's rows as segments are chosen (the others at the start)."""
"""How head/eyebrow segments are chosen: eq. 4's exact minimum, or the paper's greedy pass."""


@dataclass(frozen=True, slots=True)
class StreamOptions:
    """How a laugh is realized (the same options offline and live)."""

    fps: float = 25.0
    selection: str = "greedy"
    smoother: Smoother = DEFAULT_SMOOTHER
    seed: int = 0
    """Seeds the natural contour (for a request without prosody), Perlin noise and idle."""
    idle: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "fps", check_fps(self.fps))
        if self.selection not in SELECTION_METHODS:
            raise SynthesisError(f"selection={self.selection!r} must be 'viterbi' or 'greedy'")
        check_smoother(self.smoother)
        object.__setattr__(self, "seed", check_seed(self.seed))


class LaughStream:
    """Frames of one laugh at ``fps``, computed on demand, in blocks or one by one.

    Parameters
    ----------
    request : LaughRequest
    model : LaughModel
    fps : float
    selection : {"greedy", "viterbi"}
        ``greedy`` (the default, the paper's real-time choice) decides every segment at the
        start in about a millisecond, so no frame waits; ``viterbi`` gives the exact minimum of
        eq. 4 online, committing choices as the dynamic programme's survivors merge, at the cost
        of a longer first frame and forward steps spread over the frames.
    smoother : {"articulatory", "boundary", "mlpg"}
    seed : int
    idle : bool
        Add blinks, breathing and small head motion.

    Attributes
    ----------
    request : LaughRequest
        The request with the prosody its lips follow (and its voice should render).
    names : tuple of str
        The channel of each value of a frame.
    n_frames : int
    """

    def __init__(
        self,
        request: LaughRequest,
        model: LaughModel,
        *,
        fps: float = 25.0,
        selection: str = "greedy",
        smoother: Smoother = DEFAULT_SMOOTHER,
        seed: int = 0,
        idle: bool = True,
    ) -> None:
        options = StreamOptions(fps, selection, smoother, seed, idle)
        self.options = options
        self.model = model
        self.request = with_prosody(request, seed=options.seed)
        self.fps = options.fps
        self.n_frames = round(self.request.duration * self.fps)
        self.times = np.arange(self.n_frames) / self.fps
        inputs = model.lipjaw.inputs(self.request, self.times, seed=options.seed)
        if smoother == "boundary":
            window = inputs.window(slice(0, self.n_frames))
            lips = model.lipjaw.means(window.theta, window.frames)
        else:  # a whole-laugh trajectory
            lips = model.lipjaw.trajectory(inputs, fps=self.fps, smoother=smoother)
        self.selection = OnlineSelection(model.headbrow, self.request, method=selection)
        if selection == "greedy":
            # Greedy choices need only the past: make them all now (microseconds each).
            self.selection.decide_all()
        self._sampler = HeadBrowSampler(model.headbrow, self.request)
        self._head_brow = np.empty((self.n_frames, len(HEAD_BROW_CHANNELS)))
        self._head_brow_ready = 0
        self._pitch = HEAD_BROW_CHANNELS.index("head_pitch")
        self._body = BodyController(
            fps=self.fps, gains=model.body, seed=options.seed, frames=self.n_frames
        )
        layers = [LIP_JAW_CHANNELS, MOUTH_CHANNELS, HEAD_BROW_CHANNELS, BODY_CHANNELS]
        layers += [DUCHENNE_CHANNELS, LAUGHING_BODY_CHANNELS]
        activation_ = activation(self.request, self.times)
        laughing = laughing_body(self.request, self.times)
        # the PD controllers follow the head as it is shown: the synthesized pitch and the lift
        self._head_lift = laughing[:, LAUGHING_BODY_CHANNELS.index("head_pitch")]
        values = [lips, duchenne_mouth(lips, activation_, self.request.intensity)]
        values += [np.zeros((self.n_frames, len(names))) for names in layers[2:4]]
        values += [duchenne_face(self.request, self.times, activation_), laughing]
        if idle:
            motion = _idle_motion(options.seed)
            layers.append(motion.channels)
            values.append(motion.sample(self.times))
        self._layout = _layout_of(tuple(tuple(names) for names in layers))
        self.names = self._layout.names
        # Every layer but head/brows and the body they drive, combined for the whole laugh
        # now; those two are added to these rows as their segments are chosen.
        self._rows = self._layout.apply(values)
        self._final = (-1, 0)
        """Phonemes decided and frames final when last counted."""
        self._body_values = np.empty((self.n_frames, len(BODY_CHANNELS)))
        self._body_ready = 0
        """Frames whose body values are made (they follow the sampled head pitch)."""
        self._ready = 0
        """Rows of :attr:`_rows` complete (head/brows and body added)."""
        self._next = 0
        if selection == "greedy":  # every choice made: nothing of the laugh waits on its playing
            self._sample(self.n_frames)
            self._complete_sampled()

    @property
    def layout(self) -> ChannelLayout:
        return self._layout

    @property
    def done(self) -> bool:
        return self._next >= self.n_frames

    @property
    def time(self) -> float:
        """Time (s) of the next frame."""
        return self._next / self.fps

    def next_frame(self) -> np.ndarray:
        """The values of the next frame [shape=(len(names),)], in :attr:`names` order."""
        if self.done:
            raise SynthesisError(f"the laugh has only {self.n_frames} frames")
        return self.next_frames(1)[0]

    def next_frames(self, count: int) -> np.ndarray:
        """The values of the next ``count`` frames (fewer at the end) [shape=(n, len(names))]."""
        first = self._next
        stop = min(self.n_frames, first + max(0, int(count)))
        if stop == first:
            return np.zeros((0, len(self.names)))
        self._next = stop
        if self._ready < stop:  # rows needed now: choose, sample and complete them
            self._sample_head_brow(stop - 1)
            self._complete_sampled()
        else:
            for _ in range(stop - first):
                self._work_ahead()
        return self._rows[first:stop].copy()

    def _work_ahead(self) -> None:
        """One bounded piece of work ahead of need, as much as a live frame allows: sample the
        head/brow frames that have become final, else run the body's controllers on them,
        else add both to their rows, else a share of the forward pass."""
        if self._ready == self.n_frames:
            return
        final = self._final_frames()
        if final > self._head_brow_ready:
            self._sample(final)
        elif self._head_brow_ready > self._body_ready:
            self._follow_with_body()
        elif self._body_ready > self._ready:
            self._add_head_brow_and_body()
        else:
            self.selection.advance()

    def _complete_sampled(self) -> None:
        """Complete the rows of every sampled head/brow frame now."""
        self._follow_with_body()
        self._add_head_brow_and_body()

    def _follow_with_body(self) -> None:
        """The body's PD controllers over the sampled head/brow frames not yet followed."""
        rows = slice(self._body_ready, self._head_brow_ready)
        shown_pitch = self._head_brow[rows, self._pitch] + self._head_lift[rows]
        self._body_values[rows] = self._body.steps(PD_DISPLAY_GAIN * shown_pitch)
        self._body_ready = self._head_brow_ready

    def _add_head_brow_and_body(self) -> None:
        """Add the head/brow frames and the body following them to their rows."""
        rows = slice(self._ready, self._body_ready)
        block = self._rows[rows]
        self._layout.add(block, HEAD_BROW_LAYER, self._head_brow[rows])
        self._layout.add(block, BODY_LAYER, self._body_values[rows])
        self._ready = self._body_ready

    def frames_until(self, t: float) -> np.ndarray:
        """All frames due by time ``t`` (s) not yet emitted [shape=(n, len(names))]."""
        due = int(np.searchsorted(self.times, t, side="right"))
        return self.next_frames(due - self._next)

    def remaining(self) -> np.ndarray:
        """Every frame not yet emitted [shape=(n, len(names))]: the offline realizer's call."""
        self.selection.decide_all()
        return self.next_frames(self.n_frames - self._next)

    def _sample_head_brow(self, i: int) -> None:
        """Sample the head/brow frames up to ``i`` and every later one already final,
        choosing segments only as far as needed."""
        while self._head_brow_ready <= i:
            final = self._final_frames()
            if final <= i:
                self.selection.index(self.selection.n_decided)
                continue
            self._sample(final)

    def _final_frames(self) -> int:
        """How many frames are final: a frame at t is once every phoneme starting before
        t + smoothing_s / 2 has its segment (later joins cannot reach it)."""
        decided = self.selection.n_decided
        if decided != self._final[0]:  # changes only with the choices
            bounds = self.request.boundaries
            if decided == len(bounds) - 1:
                final = self.n_frames
            else:
                safe = bounds[decided] - DEFAULT_SMOOTHING_S / 2.0
                final = int(np.searchsorted(self.times, safe, side="left"))
            self._final = (decided, final)
        return self._final[1]

    def _sample(self, stop: int) -> None:
        frames = slice(self._head_brow_ready, stop)
        self._head_brow[frames] = self._sampler.sample(self.selection.indices(), self.times[frames])
        self._head_brow_ready = stop


@functools.cache
def _layout_of(layers: tuple[tuple[str, ...], ...]) -> ChannelLayout:
    """The layout of a stream's layers, made once per set of layers (there are two: with and
    without idle motion) rather than for every laugh."""
    return ChannelLayout.of(list(layers))


@functools.lru_cache(maxsize=16)
def _idle_motion(seed: int) -> IdleMotion:
    """The idle motion of ``seed``, made once: its blink times are drawn on first use and kept,
    so later laughs of the same seed do not draw them again (the same values either way)."""
    return IdleMotion(seed, amplitude=IDLE_AMPLITUDE)
