"""The hidden relations that generate the simulated corpus's motion, and their parameters.

Lip and jaw
    Five articulatory latents — jaw opening J, lip spread S, rounding R, upper-lip raise U,
    lip-corner raise Z — have, per pseudo-phoneme class c, a target given by a contextual
    Gaussian model ``target_t = A_c θ_t + b_c``, with the context θ_t = (energy level, voicing,
    log-pitch) of :func:`truth_context`. Like real articulators the latents do not jump to a
    new class's target at a boundary: they follow it through critically damped second-order
    dynamics (time constant :data:`ARTICULATOR_SECONDS`) run forward and backward in time, so
    the motion is continuous, anticipates the next target as much as it carries over the last
    (coarticulation) and never overshoots; the latents' smooth noise, the motor commands', goes
    through the same dynamics. Subject offsets, and a face tracker's white noise, are added. A
    fixed mixing matrix maps the latents to the 22 lip/jaw FAPs, so the FAP-level targets are
    ``W_c = M A_c`` and ``μ_c = M b_c``: the model of the paper's eq. 1–2 that training must
    recover, seen through the articulators' dynamics.
Head and eyebrows
    A slow Ornstein–Uhlenbeck baseline plus, for each segment, a pulse ``amplitude_c · g(u)``
    (u the normalised time in the segment, g a skewed half-sine that starts and ends at 0, so
    motion stays continuous across segments). Intensity scales the pulses; strong laughs add a
    backward head tilt over the episode and a frown (inner brows down and squeezed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from synthesis.faps import EYEBROW_CHANNELS, HEAD_CHANNELS, LIP_JAW_CHANNELS
from synthesis.lipjaw.smoothing import critically_damped
from synthesis.model import LaughRequest, Prosody
from synthesis.phonemes import PHONEMES, VOICED

LATENTS = ("jaw", "spread", "round", "upper", "corner")

# Rows: the 22 lip/jaw FAPs in LIP_JAW_CHANNELS order; columns: the latents (J, S, R, U, Z).
_MIX_HALF = {
    "open_jaw": (1.0, 0.0, 0.0, 0.0, 0.0),
    "lower_t_midlip": (0.05, 0.0, 0.1, -1.0, 0.0),
    "raise_b_midlip": (-0.55, 0.0, 0.15, 0.0, 0.0),
    "stretch_cornerlip": (0.0, 1.0, -0.8, 0.0, 0.3),
    "lower_t_lip_m": (0.04, 0.0, 0.08, -0.8, 0.1),
    "raise_b_lip_m": (-0.5, 0.0, 0.1, 0.0, 0.1),
    "raise_cornerlip": (-0.15, 0.0, 0.0, 0.1, 1.0),
    "depress_chin": (-0.1, 0.0, 0.2, 0.0, 0.0),
    "lower_t_midlip_o": (0.03, 0.0, 0.1, -0.9, 0.0),
    "raise_b_midlip_o": (-0.5, 0.0, 0.2, 0.0, 0.0),
    "stretch_cornerlip_o": (0.0, 1.1, -0.8, 0.0, 0.3),
    "lower_t_lip_m_o": (0.03, 0.0, 0.08, -0.75, 0.1),
    "raise_b_lip_m_o": (-0.45, 0.0, 0.1, 0.0, 0.1),
    "raise_cornerlip_o": (-0.15, 0.0, 0.0, 0.1, 1.1),
}


def _mix_row(channel: str) -> tuple[float, ...]:
    key = channel.replace("_l_", "_").replace("_r_", "_").replace("_lm", "_m").replace("_rm", "_m")
    return _MIX_HALF[key]


MIXING: np.ndarray = np.array([_mix_row(c) for c in LIP_JAW_CHANNELS])
"""Latents → lip/jaw FAPs [shape=(22, 5)]."""

# Per class: latent offsets b (J, S, R, U, Z) and gains on the context (energy, voicing, pitch).
_LIP_CLASSES: dict[str, tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]] = {
    # label: (b, gain on energy, gain on pitch); voiced classes add a voicing gain below
    "silence": ((20, 40, 0, 5, 70), (50, 5, 0, 5, 0), (0, 0, 0, 0, 0)),
    "ne": ((10, 30, 0, 0, 60), (30, 5, 0, 0, 5), (0, 0, 0, 0, 0)),
    "click": ((20, 30, 0, 5, 50), (40, 0, 0, 0, 0), (0, 0, 0, 0, 0)),
    "nasal": ((10, 30, 0, 0, 70), (40, 10, 0, 0, 10), (0, 10, 0, 0, 0)),
    "plosive": ((30, 20, 0, 5, 40), (60, 5, 0, 5, 0), (0, 0, 0, 0, 0)),
    "fricative": ((60, 40, 0, 20, 60), (150, 10, 0, 10, 5), (0, 0, 0, 0, 0)),
    "ic": ((50, 100, 0, 20, 70), (150, 40, 0, 10, 10), (20, 30, 0, 0, 0)),
    "e": ((100, 80, 0, 25, 60), (300, 40, 0, 40, 10), (30, 20, 0, 0, 0)),
    "o": ((120, -20, 80, 20, 20), (300, 0, 30, 20, 0), (30, 0, 10, 0, 0)),
    "grunt": ((60, 20, 0, 10, 30), (150, 5, 0, 10, 0), (10, 0, 0, 0, 0)),
    "cackle": ((180, 70, 0, 50, 80), (400, 30, 0, 40, 20), (40, 20, 0, 10, 0)),
    "a": ((150, 40, 0, 30, 60), (450, 20, 0, 60, 20), (40, 20, 0, 10, 0)),
    "glotstop": ((40, 30, 0, 5, 50), (100, 5, 0, 5, 0), (0, 0, 0, 0, 0)),
    "vowel": ((120, 40, 0, 25, 50), (360, 15, 0, 50, 15), (30, 15, 0, 8, 0)),
}
_VOICING_JAW_GAIN = 30.0

LATENT_NOISE_SD = np.array([25.0, 8.0, 5.0, 8.0, 8.0])
LATENT_NOISE_RHO = 0.8
"""AR(1) coefficient of the latent noise per 25-fps frame (rescaled for other rates)."""
SUBJECT_SD = np.array([20.0, 10.0, 5.0, 8.0, 15.0])
ARTICULATOR_SECONDS = 0.02
"""Time constant τ of the lips' and jaw's critically damped dynamics toward their targets
(each direction; the zero-phase response to a step rises 10–90 % in about 96 ms)."""
TRACKER_NOISE_SD = 3.0
"""White noise on every FAP (FAPU), as a face tracker adds."""

HEAD_BROW_CHANNELS = HEAD_CHANNELS + EYEBROW_CHANNELS

# Pulse amplitude per class (head pitch, yaw, roll in rad; 8 eyebrow FAPs in FAPU) and skew.
# Negative head pitch = head up/back (MPEG-4: positive pitch nods down).
_HEAD_BROW_CLASSES: dict[str, tuple[tuple[float, ...], float]] = {
    "silence": ((0.004, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "ne": ((-0.02, 0.004, 0.003, 15, 15, 12, 12, 8, 8, 0, 0), 0.7),
    "click": ((0.01, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "nasal": ((0.02, 0.005, 0.004, 5, 5, 5, 5, 3, 3, 0, 0), 1.3),
    "plosive": ((0.012, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "fricative": ((-0.035, 0.006, 0.005, 25, 25, 20, 20, 15, 15, -5, -5), 0.6),
    "ic": ((-0.025, 0.008, 0.006, 12, 12, 10, 10, 6, 6, 0, 0), 1.0),
    "e": ((-0.03, 0.008, 0.006, 14, 14, 12, 12, 8, 8, 0, 0), 1.0),
    "o": ((-0.03, 0.004, 0.004, 18, 18, 14, 14, 10, 10, 0, 0), 1.1),
    "grunt": ((0.03, 0.004, 0.004, -10, -10, -6, -6, -2, -2, 8, 8), 1.4),
    "cackle": ((-0.045, 0.012, 0.01, 20, 20, 16, 16, 10, 10, 0, 0), 0.9),
    "a": ((-0.04, 0.01, 0.008, 18, 18, 15, 15, 10, 10, 0, 0), 1.0),
    "glotstop": ((0.015, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "vowel": ((-0.03, 0.008, 0.006, 14, 14, 12, 12, 8, 8, 0, 0), 1.0),
}
BASELINE_SD = np.array([0.02, 0.03, 0.015, 6, 6, 5, 5, 4, 4, 3, 3], dtype=float)
BASELINE_SECONDS = 1.5
"""Time constant of the slow head/brow baseline (Ornstein–Uhlenbeck)."""
TILT_PER_INTENSITY = -0.15
"""Backward head tilt (rad) per unit of intensity above 0.5, over strong laughs."""
FROWN_PER_INTENSITY = np.array([0, 0, 0, -60, -60, -25, -25, 0, 0, 45, 45], dtype=float)
"""Inner brows down and squeezed per unit of intensity above 0.6 (Duchenne frown)."""

ENERGY_FLOOR = 1e-4
ENERGY_TOP = 5e-2
PITCH_REFERENCE_HZ = 300.0


@dataclass(frozen=True, slots=True)
class CorpusTruth:
    """Every hidden parameter of a simulated corpus (saved as ``truth.npz`` beside it).

    Attributes
    ----------
    lip_W : np.ndarray [shape=(14, 22, 3)]
        Per class, FAP gains on the context θ = (energy level, voicing, log-pitch).
    lip_mu : np.ndarray [shape=(14, 22)]
        Per class, FAP offsets (FAPU).
    subject_offsets : np.ndarray [shape=(S, 22)]
        Per-subject FAP offsets (added to every frame of that subject).
    head_brow_amplitude : np.ndarray [shape=(14, 11)]
        Per class, the pulse amplitude of head pitch/yaw/roll (rad) and 8 eyebrow FAPs.
    head_brow_skew : np.ndarray [shape=(14,)]
        Exponent warping each pulse's time: < 1 peaks early, > 1 peaks late.
    """

    lip_W: np.ndarray
    lip_mu: np.ndarray
    subject_offsets: np.ndarray
    head_brow_amplitude: np.ndarray
    head_brow_skew: np.ndarray

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {
            "lip_W": self.lip_W,
            "lip_mu": self.lip_mu,
            "subject_offsets": self.subject_offsets,
            "head_brow_amplitude": self.head_brow_amplitude,
            "head_brow_skew": self.head_brow_skew,
            "articulator_seconds": np.array(ARTICULATOR_SECONDS),
            "mixing": MIXING,
            "phonemes": np.array(PHONEMES),
            "lip_channels": np.array(LIP_JAW_CHANNELS),
            "head_brow_channels": np.array(HEAD_BROW_CHANNELS),
        }


def make_truth(rng: np.random.Generator, n_subjects: int) -> CorpusTruth:
    """The corpus's hidden parameters (class relations are fixed; subject offsets are drawn)."""
    W, mu = [], []
    for label in PHONEMES:
        offset, energy_gain, pitch_gain = (np.array(v, dtype=float) for v in _LIP_CLASSES[label])
        voicing_gain = np.zeros(len(LATENTS))
        if label in VOICED:
            voicing_gain[0] = _VOICING_JAW_GAIN
        A = np.column_stack([energy_gain, voicing_gain, pitch_gain])
        W.append(MIXING @ A)
        mu.append(MIXING @ offset)
    subject_latents = rng.normal(0.0, SUBJECT_SD, size=(n_subjects, len(LATENTS)))
    amplitude = np.array([_HEAD_BROW_CLASSES[p][0] for p in PHONEMES], dtype=float)
    skew = np.array([_HEAD_BROW_CLASSES[p][1] for p in PHONEMES], dtype=float)
    return CorpusTruth(
        lip_W=np.array(W),
        lip_mu=np.array(mu),
        subject_offsets=subject_latents @ MIXING.T,
        head_brow_amplitude=amplitude,
        head_brow_skew=skew,
    )


def truth_context(prosody: Prosody, times: np.ndarray) -> np.ndarray:
    """The context θ of the hidden lip model at ``times`` (s) [shape=(T, 3)].

    Columns: energy level (log energy mapped so 1e-4 → 0 and 5e-2 → 1), voicing (share of
    voiced prosody frames around t, in [0, 1]), log-pitch in octaves relative to 300 Hz
    (interpolated through unvoiced frames, 0 if the episode has no voiced frame).
    """
    frame_times = np.arange(prosody.n_frames) / prosody.rate  # frame i describes t = i / rate
    level = np.log(np.maximum(prosody.energy, ENERGY_FLOOR) / ENERGY_FLOOR)
    level /= np.log(ENERGY_TOP / ENERGY_FLOOR)
    voiced = prosody.voiced
    octaves = np.zeros(prosody.n_frames)
    if voiced.any():
        log_pitch = np.log2(prosody.pitch[voiced] / PITCH_REFERENCE_HZ)
        octaves = np.interp(frame_times, frame_times[voiced], log_pitch)
    columns = [np.interp(times, frame_times, c) for c in (level, voiced.astype(float), octaves)]
    return np.column_stack(columns)


def frame_classes(request: LaughRequest, times: np.ndarray) -> np.ndarray:
    """Index into PHONEMES of the segment holding each time [shape=(T,)]."""
    ends = request.boundaries[1:]
    positions = np.minimum(np.searchsorted(ends, times, side="right"), len(ends) - 1)
    indices = np.array([PHONEMES.index(label) for label in request.labels])
    return indices[positions]


def _ar1(rng: np.random.Generator, n: int, sd: np.ndarray, rho: float) -> np.ndarray:
    from scipy.signal import lfilter

    white = rng.normal(0.0, 1.0, size=(n, sd.size)) * sd * np.sqrt(1.0 - rho**2)
    start = rng.normal(0.0, 1.0, size=sd.size) * sd
    noise = lfilter([1.0], [1.0, -rho], white, axis=0)
    return noise + start * rho ** np.arange(1, n + 1)[:, None]


def lip_jaw_motion(
    rng: np.random.Generator,
    truth: CorpusTruth,
    request: LaughRequest,
    prosody: Prosody,
    *,
    subject: int,
    fps: float,
) -> np.ndarray:
    """Lip/jaw FAPs [shape=(T, 22)] at ``fps`` from the hidden CGM, driven by ``prosody``."""
    n_frames = round(request.duration * fps)
    times = np.arange(n_frames) / fps
    theta = truth_context(prosody, times)
    classes = frame_classes(request, times)
    target = np.einsum("tdc,tc->td", truth.lip_W[classes], theta) + truth.lip_mu[classes]
    rho = LATENT_NOISE_RHO ** (25.0 / fps)
    latent_noise = _ar1(rng, n_frames, LATENT_NOISE_SD, rho)
    # The noise is the motor commands': the articulators smooth it as they smooth the targets.
    commands = target + latent_noise @ MIXING.T
    lips = critically_damped(commands, fps, ARTICULATOR_SECONDS) + truth.subject_offsets[subject]
    return lips + rng.normal(0.0, TRACKER_NOISE_SD, size=lips.shape)


def _pulses(
    rng: np.random.Generator, truth: CorpusTruth, request: LaughRequest, times: np.ndarray
) -> np.ndarray:
    out = np.zeros((times.size, len(HEAD_BROW_CHANNELS)))
    bounds = request.boundaries
    gain = 0.4 + request.intensity
    for k, label in enumerate(request.labels):
        start, end = bounds[k], bounds[k + 1]
        inside = (times >= start) & (times < end)
        if not inside.any():
            continue
        c = PHONEMES.index(label)
        u = (times[inside] - start) / (end - start)
        shape = np.sin(np.pi * u ** truth.head_brow_skew[c])
        scale = gain * rng.lognormal(0.0, 0.3) * (1.0 + rng.normal(0.0, 0.15, size=out.shape[1]))
        out[inside] += np.outer(shape, truth.head_brow_amplitude[c] * scale)
    return out


def head_brow_motion(
    rng: np.random.Generator, truth: CorpusTruth, request: LaughRequest, *, fps: float
) -> np.ndarray:
    """Head rotation (rad) and eyebrow FAPs [shape=(T, 11)] at ``fps``."""
    n_frames = round(request.duration * fps)
    times = np.arange(n_frames) / fps
    rho = float(np.exp(-1.0 / (BASELINE_SECONDS * fps)))
    motion = _ar1(rng, n_frames, BASELINE_SD, rho) + _pulses(rng, truth, request, times)
    # Strong laughs: the head tilts back and the brows frown over the whole episode.
    envelope = np.sin(np.pi * np.clip(times / request.duration, 0.0, 1.0)) ** 0.5
    tilt = TILT_PER_INTENSITY * max(0.0, request.intensity - 0.5)
    frown = FROWN_PER_INTENSITY * max(0.0, request.intensity - 0.6)
    motion[:, 0] += tilt * envelope
    motion += np.outer(envelope, frown)
    return motion
