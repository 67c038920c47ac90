"""The simulated laughter corpus: laughlab's embedded default, deterministic from its seed.

Each episode is drawn from the laughter grammar (:mod:`synthesis.corpus.grammar`), voiced by
laughlab's laughter voice, analysed back by Praat (the same path real recordings take), and
given motion by the hidden relations of :mod:`synthesis.corpus.truth`. The hidden parameters
are saved as ``truth.npz`` so that tests can check that trained models recover them.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from synthesis.corpus.format import MANIFEST, manifest_dict, write_motion
from synthesis.corpus.grammar import CallSampler, SubjectStyle, episode_phonemes, subject_style
from synthesis.corpus.truth import CorpusTruth, head_brow_motion, lip_jaw_motion, make_truth
from synthesis.errors import SynthesisError
from synthesis.faps import MOTION_CHANNELS, channel_unit
from synthesis.model import LaughRequest, Phoneme, Track, fit_prosody

DEFAULT_SEED = 2014
DEFAULT_EPISODES = 100
DEFAULT_SUBJECTS = 4
MOTION_FPS = 25.0
"""The video rate of the paper's corpus (FaceTracker on 25 fps video)."""
AUDIO_RATE = 16000
ROOM_NOISE_RMS = 2e-4
F0_MEAN_HZ = {"female": 420.0, "male": 280.0}
"""Mean laughter F0 by sex (Bachorowski, Smoski & Owren 2001)."""
TRUTH = "truth.npz"
GENERATOR = "laughlab simulated corpus 1"


@dataclass(frozen=True, slots=True)
class SimulatedSubject:
    id: str
    sex: str
    f0_mean: float
    style: SubjectStyle


@dataclass(frozen=True, slots=True)
class EpisodePlan:
    """Everything drawn for one episode before it is rendered."""

    id: str
    subject: int
    phonemes: tuple[Phoneme, ...]
    intensity: float
    seed: int


def _subjects(rng: np.random.Generator, n: int) -> list[SimulatedSubject]:
    subjects = []
    for i in range(n):
        sex = "female" if i % 2 == 0 else "male"
        f0 = float(F0_MEAN_HZ[sex] * rng.uniform(0.9, 1.1))
        subjects.append(SimulatedSubject(f"S{i + 1:02d}", sex, f0, subject_style(rng)))
    return subjects


def plan_corpus(
    seed: int, n_episodes: int, n_subjects: int
) -> tuple[list[SimulatedSubject], list[EpisodePlan]]:
    """Draw subjects and every episode's phonemes and intensity, in a fixed order."""
    rng = np.random.default_rng(seed)
    subjects = _subjects(rng, n_subjects)
    calls = CallSampler(rng)
    episode_seeds = rng.integers(0, 2**31 - 1, size=n_episodes)
    plans = []
    for e in range(n_episodes):
        subject = e % n_subjects
        phonemes = tuple(episode_phonemes(rng, subjects[subject].style, calls))
        intensity = round(float(np.clip(rng.beta(2.5, 2.0), 0.05, 1.0)), 4)
        episode_id = f"{subjects[subject].id}_{e + 1:04d}"
        plans.append(EpisodePlan(episode_id, subject, phonemes, intensity, int(episode_seeds[e])))
    return subjects, plans


def render_episode(
    plan: EpisodePlan, subject: SimulatedSubject, truth: CorpusTruth
) -> tuple[LaughRequest, np.ndarray, Track]:
    """Voice the episode, re-extract its prosody with Praat, and generate its motion.

    Returns the request (carrying Praat's prosody), the 16 kHz audio and the motion track.
    """
    from synthesis.prosody import extract_prosody
    from synthesis.voice import VoiceName, natural_prosody, synthesize_laugh

    rng = np.random.default_rng(plan.seed)
    planned = natural_prosody(
        plan.phonemes, intensity=plan.intensity, f0_mean=subject.f0_mean, seed=plan.seed
    )
    voiced = LaughRequest(plan.phonemes, prosody=planned, intensity=plan.intensity)
    voice: VoiceName = "female" if subject.sex == "female" else "male"
    audio = synthesize_laugh(voiced, sample_rate=AUDIO_RATE, seed=plan.seed, voice=voice)
    # A recording is never digitally silent: microphone and room noise, about -75 dBFS.
    audio = audio + rng.normal(0.0, ROOM_NOISE_RMS, size=audio.size)
    measured, _ = fit_prosody(extract_prosody(audio, AUDIO_RATE), voiced.duration)
    request = LaughRequest(plan.phonemes, prosody=measured, intensity=plan.intensity)
    lips = lip_jaw_motion(rng, truth, request, measured, subject=plan.subject, fps=MOTION_FPS)
    head_brow = head_brow_motion(rng, truth, request, fps=MOTION_FPS)
    # MOTION_CHANNELS order: lip/jaw, eyebrows, head (head_brow holds head first).
    values = np.hstack([lips, head_brow[:, 3:], head_brow[:, :3]])
    track = Track.from_names(
        MOTION_FPS, MOTION_CHANNELS, [channel_unit(c) for c in MOTION_CHANNELS], values
    )
    return request, audio, track


def simulate_corpus(
    out: str | Path,
    *,
    seed: int = DEFAULT_SEED,
    episodes: int = DEFAULT_EPISODES,
    subjects: int = DEFAULT_SUBJECTS,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Write a simulated corpus to ``out`` (created; must be empty or absent).

    Same arguments → byte-identical files. ``progress(done, total)`` is called per episode.
    """
    from synthesis.audio import write_wav
    from synthesis.io import write_request

    if episodes < 1 or subjects < 1:
        raise SynthesisError(f"episodes={episodes} and subjects={subjects} must both be >= 1")
    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise SynthesisError(f"{out}: the output folder exists and is not empty")
    (out / "episodes").mkdir(parents=True, exist_ok=True)
    people, plans = plan_corpus(seed, episodes, subjects)
    truth = make_truth(np.random.default_rng([seed, 1]), subjects)
    entries = []
    for done, plan in enumerate(plans, start=1):
        request, audio, track = render_episode(plan, people[plan.subject], truth)
        stem = f"episodes/{plan.id}"
        write_wav(out / f"{stem}.wav", audio, AUDIO_RATE)
        write_request(
            LaughRequest(request.phonemes, intensity=plan.intensity), out / f"{stem}.TextGrid"
        )
        write_motion(out / f"{stem}.motion.csv", track)
        entries.append(_entry(plan, people[plan.subject].id, stem))
        if progress is not None:
            progress(done, len(plans))
    np.savez_compressed(out / TRUTH, allow_pickle=False, **truth.to_arrays())
    manifest = manifest_dict(
        fps=MOTION_FPS,
        subjects=[_subject_entry(p) for p in people],
        episodes=entries,
        extra={"simulated": {"generator": GENERATOR, "seed": seed, "truth": TRUTH}},
    )
    (out / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return out


def _entry(plan: EpisodePlan, subject: str, stem: str) -> dict[str, object]:
    return {
        "id": plan.id,
        "subject": subject,
        "audio": f"{stem}.wav",
        "segmentation": f"{stem}.TextGrid",
        "motion": f"{stem}.motion.csv",
        "intensity": round(plan.intensity, 4),
    }


def _subject_entry(subject: SimulatedSubject) -> dict[str, object]:
    # A typical adult face: FAPU reference distances in millimetres.
    fapu = {"MNS": 30.0, "MW": 50.0, "ENS": 40.0, "ES": 62.0, "IRISD": 12.0}
    return {
        "id": subject.id,
        "sex": subject.sex,
        "f0_mean_hz": round(subject.f0_mean, 1),
        "fapu_mm": fapu,
    }
