"""Rendering a laugh request to samples: source, vocal tract, loudness, silences.

The pipeline, all vectorised over the whole request:

1. a *plan* gives every segment its source recipe and vocal-tract filter (an /h/ borrows the
   filter of the call it introduces, a pause keeps the previous one so the tract rings out);
2. two sources: glottal pulses (on voiced frames of voiced classes), and noise: breath
   pulsed with the glottal flow, /h/ aspiration, whisper or hiss, bursts;
3. each filter runs over the stretches where it is used, its input weighted by a smoothed
   mask, so formants glide over ~20 ms between classes instead of switching; noise sees the
   wider formants of an open glottis;
4. a gain follows the requested energy (frame RMS), measured where the sources are active;
5. silent classes are gated to exact zeros once the tract has rung out;
6. the voice is heard in a small room (:mod:`synthesis.voice.voices`): the calls ring out
   into the pauses between them for a fifth of a second, as they do for any listener.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import signal

from synthesis.errors import SynthesisError
from synthesis.model import LaughRequest, Prosody, check_seed
from synthesis.voice.articulation import (
    ARTICULATIONS,
    SILENT,
    Articulation,
    is_h,
    shaped,
)
from synthesis.voice.contour import request_prosody
from synthesis.voice.source import burst, glottal_source
from synthesis.voice.tract import jaw_opening, jaw_swing, smooth, vocal_tract
from synthesis.voice.voices import (
    DEFAULT_VOICE,
    ROOM_DECAY_SECONDS,
    ROOM_DIRECT_TO_REVERBERANT_DB,
    ROOM_TAIL_SECONDS,
    Room,
    VoiceName,
    check_room,
    voice_profile,
)

MIN_SAMPLE_RATE = 8000
MAX_SAMPLE_RATE = 192000
MIN_F0 = 30.0
MAX_F0 = 2000.0
"""Pitch range the voice accepts: wider than any laugh (Praat tracks 75..1000 Hz here), narrow
enough to catch a contour in the wrong unit."""
LOUDNESS_HOP_SECONDS = 0.005
"""Step of the loudness stage; its window is a 5-step triangle (25 ms, shorter than Praat's
32 ms intensity window, so the energy Praat measures back is the one requested)."""
RING_OUT_SECONDS = 0.02
"""How long the vocal tract may ring into a silence before the output is gated to zero."""
PEAK_LIMIT = 0.99

_QUIET = Articulation(formants=(), voiced=False, noise=0.0)


@dataclass(frozen=True, slots=True)
class _Plan:
    """Per-segment recipes and filters, and the segment of each sample."""

    articulations: tuple[Articulation, ...]
    filters: tuple[str, ...]
    silent: np.ndarray  # [shape=(K,)] bool
    starts: np.ndarray  # [shape=(K + 1,)] sample index of each boundary
    segment: np.ndarray  # [shape=(n,)] segment index of each sample


def synthesize_laugh(
    request: LaughRequest,
    *,
    sample_rate: int = 44100,
    seed: int = 0,
    f0_mean: float | None = None,
    voice: VoiceName = DEFAULT_VOICE,
    room: Room = "small",
) -> np.ndarray:
    """The sound of a laugh request, from laughlab's parametric laughter voice.

    Voiced calls come from a glottal source at the request's pitch through formant filters
    chosen by class; fricatives are /h/ aspiration (before a call) or inhalation hiss; ``ne`` is
    breathy nasal noise; clicks and plosives are bursts; glottal stops and silences are silent.
    Voiced classes follow the request's pitch on its voiced frames and are whispered on its
    unvoiced ones; pitch on frames of unvoiced classes is ignored. The loudness follows the
    request's energy as frame RMS, in absolute terms (so Praat measures it back), limited only
    to keep peaks below 0.99. Without prosody, :func:`~synthesis.voice.with_prosody` supplies
    the natural contour of ``seed`` and ``voice`` (the one the realizer moves the lips on);
    with prosody, the intensity only sets the voice quality (louder laughs are more pressed,
    softer ones breathier), since the measured energy already holds the loudness.

    Parameters
    ----------
    request : LaughRequest
    sample_rate : int
        8000..192000 Hz.
    seed : int
        Seeds the noise, jitter and shimmer (and the natural contour): same seed, same samples.
    f0_mean : float or None
        Mean F0 (Hz) of the natural contour (None: the voice's); unused when the request
        carries prosody.
    voice : {"female", "male"}
        The register of the natural contour and the length of the vocal tract.
    room : {"small", "none"}
        ``"small"``: heard in a small room, whose tail rings into the pauses for
        :data:`~synthesis.voice.voices.ROOM_TAIL_SECONDS`; ``"none"``: the dry voice, exact
        zeros in every pause once the tract has rung out (20 ms).

    Returns
    -------
    samples : np.ndarray [shape=(round(request.duration * sample_rate),)]
        Mono float64 in [-1, 1]; sample 0 is the start of the first phoneme.

    Raises
    ------
    SynthesisError
        For a sample rate, seed, voice or room out of range, or voiced pitch outside
        30..2000 Hz.
    """
    _check_options(request, sample_rate, seed)
    check_room(room)
    profile = voice_profile(voice)
    prosody = request_prosody(request, seed=int(seed), f0_mean=f0_mean, voice=voice)
    n = round(request.duration * sample_rate)
    plan = _plan(request, n, sample_rate)
    # A stream of its own, so the voice's noise does not repeat the contour's draws.
    rng = np.random.default_rng([int(seed), 1])
    voiced, noise, activity = _excitation(plan, prosody, request.intensity, sample_rate, rng)
    # A louder laugh drops the jaw further: F1 from -15 % to +15 % (quantised, so filters cache).
    level = round(request.intensity * 20) / 20
    opening = 0.85 + 0.3 * level
    target = _frames_to_samples(prosody.energy, prosody.rate, n, sample_rate)
    calls = np.array([a.voiced for a in plan.articulations])
    voice_samples = vocal_tract(
        voiced,
        noise,
        jaw_opening(target, plan.segment, plan.starts, calls),
        filters=plan.filters,
        segment=plan.segment,
        tracts=_tracts(profile.formant_scale, opening, jaw_swing(level)),
        sample_rate=sample_rate,
    )
    samples = _follow_energy(voice_samples, activity, target, sample_rate)
    samples *= _silence_gate(plan, sample_rate)
    if room == "small":
        # Heard in the room, as Praat measures it: the tail of each call adds to the next,
        # the direct sound of a call's peak is less than its dry level.
        samples = _level_as_heard(_in_room(samples, sample_rate, rng), target, sample_rate)
    peak = float(np.max(np.abs(samples), initial=0.0))
    if peak > PEAK_LIMIT:
        samples *= PEAK_LIMIT / peak
    return samples


def _tracts(
    formant_scale: float, opening: float, swing: float
) -> dict[str, tuple[Articulation, Articulation, Articulation]]:
    """Each class's tract with the jaw closed, at the laugh's opening, and wide open (the
    opening ``1 -/+ swing`` times the laugh's); closed-mouth classes keep one tract."""
    tracts = {}
    for name, articulation in ARTICULATIONS.items():
        factors = (1.0 - swing, 1.0, 1.0 + swing) if articulation.jaw else (1.0, 1.0, 1.0)
        closed, mean, opened = (
            shaped(articulation, formant_scale=formant_scale, opening=opening * factor)
            for factor in factors
        )
        tracts[name] = (closed, mean, opened)
    return tracts


def _check_options(request: LaughRequest, sample_rate: int, seed: int) -> None:
    if isinstance(sample_rate, bool) or not isinstance(sample_rate, (int, np.integer)):
        raise SynthesisError(f"sample_rate={sample_rate!r} must be an integer number of Hz")
    if not MIN_SAMPLE_RATE <= sample_rate <= MAX_SAMPLE_RATE:
        raise SynthesisError(
            f"sample_rate={sample_rate!r} must be in {MIN_SAMPLE_RATE}..{MAX_SAMPLE_RATE} Hz"
        )
    check_seed(seed)
    if request.prosody is not None:
        pitch = request.prosody.pitch
        wrong = np.flatnonzero((pitch > 0) & ((pitch < MIN_F0) | (pitch > MAX_F0)))
        if wrong.size:
            raise SynthesisError(
                f"pitch={float(pitch[wrong[0]])!r} Hz at frame {wrong[0]} is outside the voice's "
                f"{MIN_F0:.0f}..{MAX_F0:.0f} Hz (0 marks an unvoiced frame)"
            )


def _plan(request: LaughRequest, n: int, sample_rate: float) -> _Plan:
    """Give each segment a source recipe and a vocal-tract filter name."""
    phonemes = request.phonemes
    articulations: list[Articulation] = []
    filters: list[str | None] = []
    for k, phoneme in enumerate(phonemes):
        label = phoneme.label
        if label in SILENT:
            articulations.append(_QUIET)
            filters.append(None)
        elif label == "fricative" and is_h(phonemes, k):
            # /h/ is the following vowel, voiceless: same tract, breath noise only.
            following = phonemes[k + 1].label
            articulations.append(replace(ARTICULATIONS[following], voiced=False, noise=1.0))
            filters.append(following)
        else:
            key = "inhalation" if label == "fricative" else label
            articulations.append(ARTICULATIONS[key])
            filters.append(key)
    named = [f for f in filters if f is not None] or ["vowel"]
    # A silence keeps the tract of the sound before it, so that tract rings out; a leading
    # silence takes the tract of the first sound.
    previous = named[0]
    for k, name in enumerate(filters):
        previous = name if name is not None else previous
        filters[k] = previous
    starts = np.round(request.boundaries * sample_rate).astype(np.int64)
    starts[-1] = n
    segment = np.clip(np.searchsorted(starts, np.arange(n), side="right") - 1, 0, len(phonemes) - 1)
    silent = np.array([p.label in SILENT for p in phonemes])
    return _Plan(tuple(articulations), tuple(str(f) for f in filters), silent, starts, segment)


def _excitation(
    plan: _Plan, prosody: Prosody, intensity: float, sample_rate: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sources before the vocal tract: glottal pulses, noise, and where either is active."""
    n = plan.segment.size
    table = plan.articulations
    recipes = np.array(
        [(a.voiced, a.noise, a.closing, a.jitter, a.shimmer) for a in table], dtype=np.float64
    ).reshape(len(table), 5)
    counts = np.diff(plan.starts)
    voiced_class, noise_level = np.repeat(recipes[:, 0], counts), np.repeat(recipes[:, 1], counts)
    voicing = smooth(voiced_class * _frame_voicing(prosody, n, sample_rate), 0.003, sample_rate)
    # The glottis runs only where voicing is on (computing it elsewhere would be thrown away).
    on = np.flatnonzero(voicing > 1e-9)
    closing, jitter, shimmer = recipes[plan.segment[on], 2:].T
    pulses, flow = glottal_source(
        _f0_at(prosody, on, sample_rate),
        sample_rate=sample_rate,
        # Loud laughs are pressed (a sharper closure), soft ones lax.
        closing=closing * (1.6 - intensity),
        jitter=np.ascontiguousarray(jitter),
        shimmer=np.ascontiguousarray(shimmer),
        rng=rng,
    )
    # Calls start on a breathy onset and get breathier as they run out of air; the noise
    # pulses with the glottal flow.
    lengths = np.maximum(np.diff(plan.starts), 1)[plan.segment[on]]
    progress = (on - plan.starts[plan.segment[on]]) / lengths
    shape = 0.6 + 0.9 * progress + 0.8 * np.clip(1.0 - progress / 0.15, 0.0, 1.0)
    breath = (1.3 - 0.5 * intensity) * shape * (0.35 + 0.65 * flow)
    # Unvoiced frames of a voiced class are whispered: noise through the same vowel.
    level = np.where(voiced_class > 0, 1.0, noise_level) * (1.0 - voicing)
    active = level > 0
    level[on] += voicing[on] * noise_level[on] * breath
    noise = rng.standard_normal(n) * level
    voiced = np.zeros(n)
    voiced[on] = voicing[on] * pulses
    activity = np.maximum(voicing, active)
    _add_bursts(plan, noise, activity, sample_rate, rng)
    return voiced, noise, activity


def _add_bursts(
    plan: _Plan,
    noise: np.ndarray,
    activity: np.ndarray,
    sample_rate: float,
    rng: np.random.Generator,
) -> None:
    """Add the clicks and plosive releases to ``noise`` and mark where they sound, in place."""
    for k, articulation in enumerate(plan.articulations):
        if articulation.burst != "none":
            start, stop = plan.starts[k], plan.starts[k + 1]
            samples, where = burst(
                articulation.burst, length=int(stop - start), sample_rate=sample_rate, rng=rng
            )
            noise[start:stop] += samples
            activity[start:stop] = where


def _frame_voicing(prosody: Prosody, n: int, sample_rate: float) -> np.ndarray:
    """The voicing (0/1) of each sample: that of its nearest prosody frame.

    Frame ``i`` of the prosody describes the time ``i / rate`` (as :mod:`synthesis.prosody`
    measures it).
    """
    voiced = prosody.pitch > 0
    if not voiced.any():
        return np.zeros(n)
    frame = np.rint(np.arange(n) / sample_rate * prosody.rate).astype(np.int64)
    return voiced[np.minimum(frame, prosody.n_frames - 1)].astype(np.float64)


def _f0_at(prosody: Prosody, samples: np.ndarray, sample_rate: float) -> np.ndarray:
    """F0 at the given sample indices, interpolated over the voiced frames only."""
    voiced = prosody.pitch > 0
    if not voiced.any():
        return np.full(samples.size, 100.0)
    frames = np.flatnonzero(voiced) / prosody.rate
    return np.interp(samples / sample_rate, frames, prosody.pitch[voiced])


def _in_room(samples: np.ndarray, sample_rate: float, rng: np.random.Generator) -> np.ndarray:
    """``samples`` as heard about a metre away in a small furnished room.

    The direct sound plus a diffuse tail of exponentially decaying noise (the late reverberation
    of a room, Schroeder 1962), :data:`~synthesis.voice.voices.ROOM_TAIL_SECONDS` long. The
    response has unit energy, so the loudness stays the requested one.
    """
    length = round(ROOM_TAIL_SECONDS * sample_rate)
    if samples.size == 0 or length < 2:
        return samples
    t = np.arange(length) / sample_rate
    response = rng.standard_normal(length) * np.exp(-t / ROOM_DECAY_SECONDS)
    response[0] = 0.0
    reverberant = 10 ** (-ROOM_DIRECT_TO_REVERBERANT_DB / 10)
    response *= math.sqrt(reverberant / float(np.sum(response**2)))
    response[0] = 1.0
    response /= math.sqrt(1.0 + reverberant)
    heard = signal.oaconvolve(samples, response)[: samples.size]
    # Exact zeros before the first sound and once the tail is over (the FFT leaves ~1e-17).
    index = np.arange(samples.size)
    last_sound = np.maximum.accumulate(np.where(samples != 0, index, -(10**12)))
    heard[index - last_sound >= length] = 0.0
    return heard


def _follow_energy(
    voice: np.ndarray, active: np.ndarray, target: np.ndarray, sample_rate: float
) -> np.ndarray:
    """Scale ``voice`` so that its short-time RMS follows ``target`` where sources are active.

    The RMS is measured on the active part of each window only (a window that straddles an
    onset is not boosted for its silent half); between active stretches the gain is carried
    over, so filter ringing decays at its natural level.
    """
    n = voice.size
    hop = max(1, round(LOUDNESS_HOP_SECONDS * sample_rate))
    if n == 0:
        return np.zeros(0)
    # Block means, then a triangle over 5 blocks: a 25 ms window at 5 ms steps, computed on
    # 1/hop of the samples.
    kernel = np.array([1.0, 2.0, 3.0, 2.0, 1.0]) / 9.0
    power = np.convolve(_block_means(voice**2, hop), kernel, mode="same")
    presence = np.convolve(_block_means(active, hop), kernel, mode="same")
    centres = (np.arange(power.size) + 0.5) * hop
    valid = (presence > 0.2) & (power > 1e-20)
    if not valid.any():
        return np.zeros(n)
    wanted = np.interp(centres[valid], np.arange(n), target)
    gain = wanted * np.sqrt(presence[valid] / power[valid])
    return voice * np.interp(np.arange(n), centres[valid], gain)


def _level_as_heard(heard: np.ndarray, target: np.ndarray, sample_rate: float) -> np.ndarray:
    """``heard`` with its loud stretches brought back to ``target``'s short-time RMS.

    In the room a call's peak loses part of its direct sound to the tail and gains the tail of
    what came before: a small level change, measured on the loud blocks only (over 30 % of the
    loudest; tails and pauses carry the gain of the sound around them).
    """
    n = heard.size
    hop = max(1, round(LOUDNESS_HOP_SECONDS * sample_rate))
    if n == 0:
        return heard
    kernel = np.array([1.0, 2.0, 3.0, 2.0, 1.0]) / 9.0
    power = np.convolve(_block_means(heard**2, hop), kernel, mode="same")
    wanted = np.sqrt(np.convolve(_block_means(target**2, hop), kernel, mode="same"))
    loud = (wanted > 0.3 * wanted.max(initial=0.0)) & (power > 1e-20)
    if not loud.any():
        return heard
    centres = (np.arange(power.size) + 0.5) * hop
    gain = wanted[loud] / np.sqrt(power[loud])
    return heard * np.interp(np.arange(n), centres[loud], gain)


def _block_means(values: np.ndarray, hop: int) -> np.ndarray:
    """Means of consecutive blocks of ``hop`` samples (the last one may be shorter).

    Returns
    -------
    means : np.ndarray [shape=(ceil(n / hop),)]
    """
    sums = np.add.reduceat(values, np.arange(0, values.size, hop))
    counts = np.diff(np.append(np.arange(0, values.size, hop), values.size))
    return sums / counts


def _silence_gate(plan: _Plan, sample_rate: float) -> np.ndarray:
    """1 where sound may be, 0 in silences once the tract has rung out.

    A silence passes the ring-out of the sound before it for :data:`RING_OUT_SECONDS`, then
    fades to zero over 10 ms; nothing leaks into a silence ahead of the sound that follows it,
    so every sound starts exactly at its phoneme.
    """
    sounding = ~plan.silent[plan.segment]
    index = np.arange(sounding.size)
    last_sound = np.maximum.accumulate(np.where(sounding, index, -(10**12)))
    since = index - last_sound
    ring, fade = RING_OUT_SECONDS * sample_rate, 0.01 * sample_rate
    return np.clip((ring + fade - since) / fade, 0.0, 1.0)


def _frames_to_samples(values: np.ndarray, rate: float, n: int, sample_rate: float) -> np.ndarray:
    """Linear interpolation of frame values (frame ``i`` at ``i / rate``) onto sample times."""
    if values.size == 0:
        return np.zeros(n)
    return np.interp(np.arange(n) / sample_rate, np.arange(values.size) / rate, values)
