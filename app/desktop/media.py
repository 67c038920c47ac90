"""Everything the agent will perform in a session, prepared before the first screen.

Speech (espeak-ng or the study's recordings) with its lip motion from the phoneme timings, the
polite smile while the agent asks its riddle, the amused smile and the laughs with their sound.
Preparing takes a few seconds at the setup screen; the render loop then only indexes arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from app.desktop.performer import Cue
from experiment.config import Riddle, StudyConfig
from experiment.plan import Plan
from experiment.speech import Speech, SpeechCache, load_recording
from synthesis.audio import resample
from synthesis.bundle import LaughModel
from synthesis.expressions import SmileKind, smile
from synthesis.model import LaughRequest
from synthesis.speech import speech_motion
from synthesis.timeline import compose
from synthesis.voice.voices import VoiceName

FPS = 60.0
"""Frame rate of the prepared motion (the display's rate; the renderer picks by time)."""


@dataclass(frozen=True, slots=True)
class Media:
    """A session's performances.

    Attributes
    ----------
    speech : dict
        ``(riddle id, "question" | "answer")`` → the agent saying it.
    laughs : dict
        Laugh request file → the laugh with its sound.
    amused_smile : Cue
    """

    speech: dict[tuple[str, str], Cue]
    laughs: dict[Path, Cue]
    amused_smile: Cue


def spoken(speech: Speech, *, polite: bool, sample_rate: int, fps: float = FPS) -> Cue:
    """The agent saying ``speech``: lips on its phonemes, a polite smile for a question."""
    duration = speech.duration_s
    phones = [(p.label, p.start_s, p.end_s) for p in speech.phonemes if p.end_s > p.start_s]
    n_frames = max(1, round(duration * fps))
    tracks = [speech_motion(phones, fps=fps, duration=duration)]
    if polite:
        tracks.append(smile("polite", fps=fps, duration=duration))
    motion = compose([(0.0, track) for track in tracks], fps=fps, duration=n_frames / fps)
    sound = resample(speech.samples, speech.sample_rate, sample_rate)
    return Cue(motion.names, motion.values, fps, sound, sample_rate)


def laughing(
    request_path: Path,
    model: LaughModel,
    *,
    sample_rate: int,
    fps: float = FPS,
    voice: VoiceName = "female",
) -> Cue:
    """A laugh from its request file, performed: the realizer's motion and the laughter voice.

    A recording (``.wav``, ``.flac``) is heard as it is (resampled to ``sample_rate``), with the
    motion synthesized from its transcription on its own prosody.
    """
    from synthesis.io import RECORDING_SUFFIXES, read_recording, read_request
    from synthesis.perform import perform
    from synthesis.transcription import LaughRecording

    laugh: LaughRecording | LaughRequest
    if request_path.suffix.lower() in RECORDING_SUFFIXES:
        laugh = read_recording(request_path, transcriber=model.transcriber)
    else:
        laugh = read_request(request_path)
    performed = perform(laugh, model, fps=fps, sample_rate=sample_rate, idle=False, voice=voice)
    animation = performed.animation
    assert animation is not None  # a model was given
    return Cue(animation.names, animation.values, fps, performed.sound, sample_rate)


def smiling(duration: float, *, kind: SmileKind = "amused", fps: float = FPS) -> Cue:
    """A silent smile lasting ``duration`` s (amused: the control conditions' reaction)."""
    track = smile(kind, fps=fps, duration=duration)
    return Cue(track.names, track.values, fps, None)


def say(config: StudyConfig, cache: SpeechCache, riddle: Riddle, part: str) -> Speech:
    """The riddle's question or answer as the agent speaks it (a recording wins over TTS)."""
    audio = riddle.question_audio if part == "question" else riddle.answer_audio
    labels = riddle.question_labels if part == "question" else riddle.answer_labels
    if audio is not None:
        return load_recording(audio, labels)
    text = riddle.question if part == "question" else riddle.answer
    voice = config.voice
    return cache.speak(text, voice=voice.voice, rate=voice.rate, pitch=voice.pitch)


def prepare_media(
    config: StudyConfig, plan: Plan, cache: SpeechCache, *, model: LaughModel, sample_rate: int
) -> Media:
    """Prepare every performance of ``plan`` (all four trials, so a resume needs nothing new)."""
    speech = {}
    for trial in plan.trials:
        if trial.role != "speaks":
            continue
        for part in ("question", "answer"):
            said = say(config, cache, trial.riddle, part)
            speech[(trial.riddle.id, part)] = spoken(
                said, polite=part == "question", sample_rate=sample_rate
            )
    agent = config.agent
    laughs = {
        path: laughing(path, model, sample_rate=sample_rate, voice=agent.laugh_voice)
        for path in dict.fromkeys((agent.speaks_laugh, agent.listens_laugh))
    }
    return Media(speech, laughs, smiling(agent.smile_s))
