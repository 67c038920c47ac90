"""The agent's speech: espeak-ng text-to-speech with phoneme timings for lip sync, cached on disk.

espeak-ng's C library (``libespeak-ng.so.1``) is called through :mod:`ctypes`: its synthesis
callback hands over the samples together with phoneme events at sample positions, which is the
timing lip sync needs (the command-line program prints phonemes without times). A recorded WAV
per riddle part, with an optional HTK label file of its phonemes, replaces text-to-speech.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import functools
import hashlib
import json
import os
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from experiment.config import Riddle, VoiceConfig
from experiment.errors import ExperimentError

_EVENT_PHONEME = 7
_EVENT_LIST_TERMINATED = 0
_AUDIO_OUTPUT_RETRIEVAL = 1
_INITIALIZE_PHONEME_EVENTS = 0x0001
_PARAMETER_RATE, _PARAMETER_PITCH = 1, 3
_CHARS_UTF8 = 1
CACHE_VERSION = 1
"""Bumped when the cached files change meaning (part of every cache key)."""


@dataclass(frozen=True, slots=True)
class SpeechPhoneme:
    """One phoneme of synthesized or labelled speech: espeak-ng mnemonic and its times (s)."""

    label: str
    start_s: float
    end_s: float


@dataclass(frozen=True, slots=True)
class Speech:
    """A spoken text: mono samples and the phonemes with their times.

    Attributes
    ----------
    samples : np.ndarray [shape=(n,)]
        Float samples in [-1, 1], read-only.
    sample_rate : int
    phonemes : tuple of SpeechPhoneme
        In time order; empty for a recording without labels.
    """

    samples: np.ndarray
    sample_rate: int
    phonemes: tuple[SpeechPhoneme, ...]

    @property
    def duration_s(self) -> float:
        return len(self.samples) / self.sample_rate


class _EspeakVoice(ctypes.Structure):
    _fields_ = (
        ("name", ctypes.c_char_p),
        ("languages", ctypes.c_void_p),
        ("identifier", ctypes.c_char_p),
        ("gender", ctypes.c_ubyte),
        ("age", ctypes.c_ubyte),
        ("variant", ctypes.c_ubyte),
        ("xx1", ctypes.c_ubyte),
        ("score", ctypes.c_int),
        ("spare", ctypes.c_void_p),
    )


class _EspeakEvent(ctypes.Structure):
    _fields_ = (
        ("type", ctypes.c_int),
        ("unique_identifier", ctypes.c_uint),
        ("text_position", ctypes.c_int),
        ("length", ctypes.c_int),
        ("audio_position", ctypes.c_int),
        ("sample", ctypes.c_int),
        ("user_data", ctypes.c_void_p),
        ("id", ctypes.c_char * 8),
    )


_CALLBACK = ctypes.CFUNCTYPE(
    ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.POINTER(_EspeakEvent)
)


class _Espeak:
    """The process's one espeak-ng engine (the C library keeps global state: one at a time)."""

    def __init__(self) -> None:
        name = ctypes.util.find_library("espeak-ng") or "libespeak-ng.so.1"
        try:
            self.lib = ctypes.CDLL(name)
        except OSError:
            raise ExperimentError(
                "espeak-ng's library is not installed (Debian package libespeak-ng1)"
            ) from None
        with _no_sound_server():
            self.sample_rate = self.lib.espeak_Initialize(
                _AUDIO_OUTPUT_RETRIEVAL, 0, None, _INITIALIZE_PHONEME_EVENTS
            )
        if self.sample_rate <= 0:
            raise ExperimentError(f"espeak-ng failed to start (code {self.sample_rate})")
        self.lock = threading.Lock()
        self.voices, self.variants = self._known_voices()
        self._chunks: list[bytes] = []
        self._events: list[tuple[int, str]] = []
        self._callback = _CALLBACK(self._collect)  # kept referenced: C holds the pointer
        self.lib.espeak_SetSynthCallback(self._callback)

    def _known_voices(self) -> tuple[set[str], set[str]]:
        """Names, identifiers and languages of the installed voices; the variant names."""
        self.lib.espeak_ListVoices.restype = ctypes.POINTER(ctypes.POINTER(_EspeakVoice))
        listed = self.lib.espeak_ListVoices(None)
        names: set[str] = set()
        index = 0
        while listed[index]:
            voice = listed[index].contents
            for text in (voice.name, voice.identifier):
                if text:
                    names.update({text.decode().lower(), text.decode().lower().rsplit("/", 1)[-1]})
            names.update(_languages(voice.languages))
            index += 1
        path = ctypes.c_char_p()
        self.lib.espeak_Info(ctypes.byref(path))
        folder = Path(path.value.decode()) / "voices" / "!v" if path.value else None
        variants = (
            {p.name.lower() for p in folder.iterdir()} if folder and folder.is_dir() else set()
        )
        return names, variants

    def check_voice(self, voice: str) -> None:
        base, _, variant = voice.lower().partition("+")
        if base not in self.voices or (variant and self.variants and variant not in self.variants):
            raise ExperimentError(f"espeak-ng has no voice {voice!r}")

    def _collect(self, wav: ctypes._Pointer, count: int, events: ctypes._Pointer) -> int:
        if count > 0:
            self._chunks.append(ctypes.string_at(wav, count * 2))
        index = 0
        while events[index].type != _EVENT_LIST_TERMINATED:
            event = events[index]
            if event.type == _EVENT_PHONEME:
                label = bytes(event.id).split(b"\0")[0].decode("ascii", "replace")
                self._events.append((event.sample, label))
            index += 1
        return 0

    def speak(self, text: str, *, voice: str, rate: int, pitch: int) -> Speech:
        self.check_voice(voice)
        with self.lock:
            if self.lib.espeak_SetVoiceByName(voice.encode()) != 0:
                raise ExperimentError(f"espeak-ng has no voice {voice!r}")
            self.lib.espeak_SetParameter(_PARAMETER_RATE, int(rate), 0)
            self.lib.espeak_SetParameter(_PARAMETER_PITCH, int(pitch), 0)
            self._chunks, self._events = [], []
            data = text.encode("utf-8") + b"\0"
            code = self.lib.espeak_Synth(data, len(data), 0, 1, 0, _CHARS_UTF8, None, None)
            self.lib.espeak_Synchronize()
            if code != 0:
                raise ExperimentError(f"espeak-ng could not speak {text!r} (code {code})")
            pcm = np.frombuffer(b"".join(self._chunks), dtype="<i2")
            events = list(self._events)
        samples = pcm.astype(np.float64) / 32768.0
        return _speech(samples, self.sample_rate, events)


NO_SOUND_SERVER = "unix:/nonexistent/laughlab-retrieves-samples-only"


@contextlib.contextmanager
def _no_sound_server() -> Iterator[None]:
    """espeak-ng's audio start-up (libpcaudio) opens a test connection to the sound server even
    when samples are only retrieved, and PulseAudio's client then leaves ``~/.config/pulse`` and
    ``$TMPDIR/pulse-*`` behind. Pointed at no server for that moment, it creates nothing."""
    previous = os.environ.get("PULSE_SERVER")
    os.environ["PULSE_SERVER"] = NO_SOUND_SERVER
    try:
        yield
    finally:
        if previous is None:
            os.environ.pop("PULSE_SERVER", None)
        else:
            os.environ["PULSE_SERVER"] = previous


def _languages(pointer: int | None) -> set[str]:
    """espeak-ng's language list: (priority byte, NUL-terminated name) pairs, then a zero byte."""
    found: set[str] = set()
    if not pointer:
        return found
    offset = 0
    while ctypes.string_at(pointer + offset, 1) != b"\0":  # a zero priority ends the list
        name = ctypes.string_at(pointer + offset + 1)
        found.add(name.decode("utf-8", "replace").lower())
        offset += len(name) + 2
    return found


def _speech(samples: np.ndarray, sample_rate: int, events: list[tuple[int, str]]) -> Speech:
    duration = len(samples) / sample_rate
    starts = [min(sample / sample_rate, duration) for sample, _ in events]
    phonemes = tuple(
        SpeechPhoneme(label, start, starts[i + 1] if i + 1 < len(starts) else duration)
        for i, ((_, label), start) in enumerate(zip(events, starts, strict=True))
    )
    samples = np.ascontiguousarray(samples, dtype=np.float64)
    samples.setflags(write=False)
    return Speech(samples, int(sample_rate), phonemes)


@functools.cache
def _engine() -> _Espeak:
    return _Espeak()


def check_voice(voice: str) -> None:
    """Raise :class:`ExperimentError` unless espeak-ng has ``voice`` (``fr+f3``, ``en-us``)."""
    _engine().check_voice(voice)


def synthesize_speech(text: str, *, voice: str, rate: int = 150, pitch: int = 50) -> Speech:
    """Speak ``text`` with espeak-ng.

    Parameters
    ----------
    text : str
        What to say (UTF-8; French and English punctuation are fine).
    voice : str
        An espeak-ng voice, with an optional variant: ``fr``, ``fr+f3``, ``en-us+m2``.
    rate : int
        Words per minute (80–450).
    pitch : int
        Base pitch, 0–100.

    Returns
    -------
    Speech
        Samples at espeak-ng's rate (22050 Hz) and the phonemes with their times.
    """
    if not text.strip():
        raise ExperimentError(f"nothing to say ({text!r})")
    return _engine().speak(text, voice=voice, rate=rate, pitch=pitch)


SPEECH_CACHE_BYTES = 64 * 2**20
"""The speech cache's default bound: past it, the entries used longest ago are removed."""


class SpeechCache:
    """Synthesized speech kept on disk, so a study speaks each riddle once per voice.

    The folder (mode 0700) and its files (0600) are private; it holds at most ``max_bytes``:
    after a new entry, those used longest ago are removed until three quarters remain. An
    unreadable entry (half-written, damaged, edited) is synthesized again.

    Parameters
    ----------
    folder : Path
        Where the ``.npy`` and ``.json`` files go (created when first needed).
    max_bytes : int
        The bound on the folder's entries.
    """

    def __init__(self, folder: str | Path, *, max_bytes: int = SPEECH_CACHE_BYTES) -> None:
        self.folder = Path(folder)
        self.max_bytes = int(max_bytes)

    def speak(self, text: str, *, voice: str, rate: int = 150, pitch: int = 50) -> Speech:
        """Like :func:`synthesize_speech`, from the cache when this text was spoken before."""
        key = json.dumps([CACHE_VERSION, text, voice, int(rate), int(pitch)], ensure_ascii=False)
        stem = self.folder / hashlib.sha256(key.encode()).hexdigest()[:24]
        cached = _read_cached(stem)
        if cached is not None:
            return cached
        speech = synthesize_speech(text, voice=voice, rate=rate, pitch=pitch)
        _write_cached(stem, speech)
        self.prune()
        return speech

    def prune(self) -> None:
        """Remove the entries used longest ago while the folder holds more than ``max_bytes``."""
        entries: dict[Path, list[os.stat_result]] = {}
        for path in self.folder.glob("*.*"):
            with contextlib.suppress(OSError):
                entries.setdefault(path.with_suffix(""), []).append(path.stat())
        total = sum(info.st_size for infos in entries.values() for info in infos)
        if total <= self.max_bytes:
            return
        by_use = sorted(entries, key=lambda stem: max(i.st_mtime for i in entries[stem]))
        for stem in by_use:
            if total <= self.max_bytes * 3 // 4:
                break
            for suffix in (".npy", ".json"):
                with contextlib.suppress(OSError):
                    stem.with_suffix(suffix).unlink()
            total -= sum(info.st_size for info in entries[stem])


def _read_cached(stem: Path) -> Speech | None:
    try:
        meta = json.loads(stem.with_suffix(".json").read_text(encoding="utf-8"))
        pcm = np.load(stem.with_suffix(".npy"), allow_pickle=False)
        events = [(int(sample), str(label)) for sample, label in meta["phonemes"]]
        sample_rate = int(meta["sample_rate"])
        if pcm.ndim != 1 or not 8000 <= sample_rate <= 192000:
            return None
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError):
        return None  # absent, half-written by a killed run, or damaged: synthesize again
    with contextlib.suppress(OSError):
        os.utime(stem.with_suffix(".npy"))  # used now (the pruning keeps what is used)
    return _speech(pcm.astype(np.float64) / 32768.0, sample_rate, events)


def _write_cached(stem: Path, speech: Speech) -> None:
    stem.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    rate = speech.sample_rate
    pcm = np.round(speech.samples * 32768.0).clip(-32768, 32767).astype("<i2")
    meta = {
        "sample_rate": rate,
        "phonemes": [[round(p.start_s * rate), p.label] for p in speech.phonemes],
    }
    # Written to temporary names and renamed: a kill mid-write leaves no half file behind.
    for suffix, content in (
        (".npy", lambda stream: np.save(stream, pcm, allow_pickle=False)),
        (".json", lambda stream: stream.write(json.dumps(meta).encode())),
    ):
        temporary = stem.with_name(f"{stem.name}.{os.getpid()}.tmp{suffix}")
        temporary.unlink(missing_ok=True)
        descriptor = os.open(temporary, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
        with os.fdopen(descriptor, "wb") as stream:
            content(stream)
        os.replace(temporary, stem.with_suffix(suffix))


def load_recording(audio: str | Path, labels: str | Path | None = None) -> Speech:
    """A recorded riddle part, with phonemes from an HTK label file when one is given.

    Parameters
    ----------
    audio : str or Path
        Any sound file :func:`synthesis.audio.read_audio` reads.
    labels : str or Path, optional
        HTK ``.lab``: one ``start end label`` line per phoneme, times in 100 ns units.
    """
    from synthesis.audio import read_audio
    from synthesis.errors import SynthesisError

    try:
        samples, rate = read_audio(audio)
    except SynthesisError as error:
        raise ExperimentError(str(error)) from None
    phonemes = () if labels is None else _read_labels(Path(labels))
    frozen = np.clip(samples, -1.0, 1.0)
    frozen.setflags(write=False)
    return Speech(frozen, round(rate), phonemes)


def _read_labels(path: Path) -> tuple[SpeechPhoneme, ...]:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as error:
        raise ExperimentError(f"{path}: cannot read the label file ({error.strerror})") from None
    phonemes = []
    for number, line in enumerate(lines, start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            start, end, label = int(fields[0]) / 1e7, int(fields[1]) / 1e7, fields[2]
        except (ValueError, IndexError):
            raise ExperimentError(
                f"{path}: line {number}: expected 'start end label' ({line!r})"
            ) from None
        if end <= start:
            raise ExperimentError(f"{path}: line {number}: end must be after start ({line!r})")
        phonemes.append(SpeechPhoneme(label, start, end))
    return tuple(phonemes)


def speech_bounds(
    samples: np.ndarray, sample_rate: float, *, floor_db: float = -35.0
) -> tuple[float, float]:
    """Where speech really starts and ends: the first and last loud 10 ms frames.

    A frame is loud when its RMS is within ``floor_db`` of the loudest frame's.

    Parameters
    ----------
    samples : np.ndarray [shape=(n,)]
    sample_rate : float

    Returns
    -------
    (start_s, end_s) : tuple of float
        ``(0, 0)`` for silence.
    """
    hop = max(1, round(sample_rate / 100))
    count = len(samples) // hop
    if count == 0:
        return 0.0, 0.0
    frames = np.asarray(samples[: count * hop], dtype=np.float64).reshape(count, hop)
    rms = np.sqrt(np.mean(frames**2, axis=1))
    if rms.max() <= 0:
        return 0.0, 0.0
    loud = np.flatnonzero(rms >= rms.max() * 10 ** (floor_db / 20))
    if len(loud) == 0:
        return 0.0, 0.0
    return float(loud[0] * hop / sample_rate), float((loud[-1] + 1) * hop / sample_rate)


def riddle_speech(
    riddle: Riddle, part: Literal["question", "answer"], *, voice: VoiceConfig, cache: SpeechCache
) -> Speech:
    """What the agent says for one part of a riddle: its recording if configured, else TTS."""
    audio = riddle.question_audio if part == "question" else riddle.answer_audio
    labels = riddle.question_labels if part == "question" else riddle.answer_labels
    if audio is not None:
        return load_recording(audio, labels)
    text = riddle.question if part == "question" else riddle.answer
    return cache.speak(text, voice=voice.voice, rate=voice.rate, pitch=voice.pitch)
