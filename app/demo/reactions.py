"""The agent's reactions in the study's four conditions, as one video with sound and a sheet.

Per condition, in the paper's order SS, SL, LS, LL: when the agent **speaks** it says a riddle's
answer (espeak-ng, lips from its phoneme timings) and then reacts; when it **listens** it
attends for a moment (a small nod) and then reacts. It reacts with an amused smile (S) or with
the study's reaction laugh (L: the shipped laugh request, synthesized with the demo's model and
voiced by laughlab's laughter voice). Idle motion runs under everything.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from experiment.design import CONDITIONS
from synthesis.bundle import LaughModel
from synthesis.model import Animation, Track

if TYPE_CHECKING:
    from experiment.config import StudyConfig
    from synthesis.voice import VoiceName

FPS = 25.0
SAMPLE_RATE = 44100
SIZE = (1280, 720)
GAP_S = 1.0
LISTEN_S = 1.6
NAMES = {
    "SS": "agent speaks, smiles",
    "SL": "agent speaks, laughs",
    "LS": "agent listens, smiles",
    "LL": "agent listens, laughs",
}


@dataclass(frozen=True, slots=True)
class Clip:
    """What happens in one condition: tracks and sounds placed relative to its start."""

    condition: str
    tracks: tuple[tuple[float, Track], ...]
    sounds: tuple[tuple[float, np.ndarray], ...]
    duration: float
    reaction: tuple[float, float]
    """When the reaction starts and ends (s, relative to the clip)."""


def _nod(duration: float) -> Track:
    """An attentive listener's small nods (head pitch down and back, 0.4 Hz)."""
    times = np.arange(round(duration * FPS)) / FPS
    pitch = 0.035 * np.sin(np.pi * times / duration) * (0.5 - 0.5 * np.cos(2 * np.pi * 0.4 * times))
    return Track.from_names(FPS, ["head_pitch"], ["rad"], pitch[:, None])


def _speaking(text: str, voice: str, cache: Path) -> tuple[Track, np.ndarray, float]:
    from app.desktop.media import resample
    from experiment.speech import SpeechCache
    from synthesis.speech import speech_motion

    speech = SpeechCache(cache).speak(text, voice=voice)
    phones = [(p.label, p.start_s, p.end_s) for p in speech.phonemes]
    lips = speech_motion(phones, fps=FPS, duration=speech.duration_s)
    return lips, resample(speech.samples, speech.sample_rate, SAMPLE_RATE), speech.duration_s


def _reaction(
    condition: str, model: LaughModel, laugh_path: Path, voice: VoiceName
) -> tuple[Track, np.ndarray | None]:
    from synthesis.expressions import smile
    from synthesis.io import read_request
    from synthesis.perform import perform

    if condition.endswith("S"):
        return smile("amused", fps=FPS), None
    performed = perform(
        read_request(laugh_path), model, fps=FPS, sample_rate=SAMPLE_RATE, idle=False, voice=voice
    )
    return performed.motion(), performed.voice()


def make_clip(
    condition: str, model: LaughModel, cache: Path, *, config: StudyConfig | None = None
) -> Clip:
    """One condition's performance, from a study's first riddle and reaction laughs, laughed in
    its laughter voice (``[agent] laugh_voice``); by default the English study's."""
    from app.demo.studies import STUDY
    from experiment.config import load_config

    config = load_config(STUDY) if config is None else config
    speaks = condition.startswith("S")
    laugh = config.agent.speaks_laugh if speaks else config.agent.listens_laugh
    reaction, laugh_sound = _reaction(condition, model, laugh, config.agent.laugh_voice)
    tracks: list[tuple[float, Track]] = []
    sounds: list[tuple[float, np.ndarray]] = []
    if speaks:
        lips, voice, lead = _speaking(config.riddles[0].answer, config.voice.voice, cache)
        tracks.append((0.3, lips))
        sounds.append((0.3, voice))
        lead += 0.3 + config.agent.reaction_delay_s
    else:
        lead = LISTEN_S
        tracks.append((0.0, _nod(LISTEN_S)))
    tracks.append((lead, reaction))
    if laugh_sound is not None:
        sounds.append((lead, laugh_sound))
    window = (lead, lead + reaction.duration)
    return Clip(condition, tuple(tracks), tuple(sounds), window[1] + GAP_S, window)


def _timeline(clips: list[Clip]) -> tuple[list[tuple[float, Track]], np.ndarray, list[float]]:
    placements: list[tuple[float, Track]] = []
    starts: list[float] = []
    start = 0.0
    total = sum(c.duration for c in clips)
    audio = np.zeros(round(total * SAMPLE_RATE) + SAMPLE_RATE)
    for clip in clips:
        starts.append(start)
        placements.extend((start + offset, track) for offset, track in clip.tracks)
        for offset, sound in clip.sounds:
            first = round((start + offset) * SAMPLE_RATE)
            audio[first : first + sound.size] += sound[: audio.size - first]
        start += clip.duration
    return placements, np.clip(audio[: round(total * SAMPLE_RATE)], -1.0, 1.0), starts


def render_reactions(model_path: Path, out: Path) -> tuple[Path, Path]:
    """``out/reactions.mp4`` (with sound) and ``out/reactions.png`` (one frame per condition)."""
    from tqdm import tqdm

    from app.agent.model import build_agent
    from app.agent.pose import PoseTrack
    from app.demo.studies import STUDY
    from app.render.camera import preset
    from app.render.offscreen import OffscreenRenderer
    from app.render.video import write_mp4
    from experiment.config import load_config
    from synthesis.bundle import load_model
    from synthesis.idle import IdleMotion
    from synthesis.timeline import compose

    video, sheet = out / "reactions.mp4", out / "reactions.png"
    if video.is_file() and sheet.is_file():
        return video, sheet
    model = load_model(model_path)
    config = load_config(STUDY)
    clips = [make_clip(c, model, out / "speech-cache", config=config) for c in CONDITIONS]
    placements, audio, starts = _timeline(clips)
    total = sum(c.duration for c in clips)
    animation = compose(placements, fps=FPS, duration=total, idle=IdleMotion(7))
    agent = build_agent(config.agent.style)  # the study's agent
    track = PoseTrack(agent, animation)
    renderer = OffscreenRenderer(agent, SIZE)
    camera = preset("front")
    apex_frames = [_apex(animation, start, clip) for start, clip in zip(starts, clips, strict=True)]
    stills = [renderer.render(track.pose(f), camera) for f in apex_frames]
    _write_sheet(sheet, stills)
    frames = (
        renderer.render(track.pose(i), camera)
        for i in tqdm(
            range(track.n_frames), desc="video", unit="frame", leave=False, file=sys.stderr
        )
    )
    partial = out / "reactions.partial.mp4"
    write_mp4(partial, frames, size=SIZE, fps=FPS, audio=audio, sample_rate=SAMPLE_RATE)
    partial.rename(video)
    return video, sheet


def _apex(animation: Animation, start: float, clip: Clip) -> int:
    """The frame of the reaction where mouth opening and smile together are largest."""
    first, last = (round((start + t) * FPS) for t in clip.reaction)
    expression = animation.column("open_jaw") + 2.0 * animation.column("raise_l_cornerlip")
    return first + int(np.argmax(expression[first:last]))


def _write_sheet(path: Path, stills: list[np.ndarray]) -> None:
    """The four reaction apexes side by side, each captioned with its condition."""
    from PIL import Image, ImageDraw, ImageFont

    from app.render.offscreen import contact_sheet

    captioned = []
    for condition, still in zip(CONDITIONS, stills, strict=True):
        image = Image.fromarray(still)
        draw = ImageDraw.Draw(image)
        font = ImageFont.load_default(size=44)
        draw.text((32, 24), f"{condition}: {NAMES[condition]}", fill=(30, 34, 44), font=font)
        captioned.append(np.asarray(image))
    Image.fromarray(contact_sheet(captioned, columns=2)).save(path)
