"""The laughlab corpus format: a manifest and, per episode, audio, segmentation and motion.

See ``docs/corpus-format.md`` for the layout a lab fills from its own recordings. The loader
streams: :meth:`Corpus.episodes` reads one episode's files at a time.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.faps import MOTION_CHANNELS, channel_unit
from synthesis.model import LaughRequest, Track, check_fps, fit_prosody
from synthesis.phonemes import normalize_label

FORMAT_NAME = "laughlab-corpus"
FORMAT_VERSION = 1
MANIFEST = "manifest.json"
FAPU_NAMES = ("MNS", "MW", "ENS", "ES", "IRISD")


@dataclass(frozen=True, slots=True)
class Subject:
    """One recorded person. ``fapu_mm`` holds their face's FAPU reference distances (mm)."""

    id: str
    sex: str = "unknown"
    fapu_mm: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class EpisodeEntry:
    """One episode as the manifest lists it (paths relative to the corpus folder)."""

    id: str
    subject: str
    audio: str
    segmentation: str
    motion: str
    intensity: float = 0.5


@dataclass(frozen=True, slots=True)
class Episode:
    """A loaded episode: the laugh request (with Praat prosody of its audio) and its motion."""

    id: str
    subject: str
    request: LaughRequest
    motion: Track
    audio_path: Path


@dataclass(frozen=True, slots=True)
class Corpus:
    """An opened corpus: its manifest, checked; episodes load lazily."""

    root: Path
    fps: float
    channels: tuple[str, ...]
    subjects: tuple[Subject, ...]
    entries: tuple[EpisodeEntry, ...]
    label_map: Mapping[str, str]
    extra: Mapping[str, Any] = field(default_factory=dict)

    def episodes(self, *, subjects: set[str] | None = None) -> Iterator[Episode]:
        """Load episodes one at a time (optionally only those of ``subjects``)."""
        for entry in self.entries:
            if subjects is None or entry.subject in subjects:
                yield load_episode(self, entry)

    @property
    def subject_ids(self) -> tuple[str, ...]:
        return tuple(s.id for s in self.subjects)


def _fail(path: Path, what: str) -> SynthesisError:
    return SynthesisError(f"{path}: {what}")


def _require(data: Mapping[str, Any], key: str, kind: type | tuple[type, ...], path: Path) -> Any:
    if key not in data:
        raise _fail(path, f"missing key {key!r}")
    value = data[key]
    if not isinstance(value, kind) or isinstance(value, bool):
        raise _fail(path, f"key {key!r} has the wrong type ({value!r})")
    return value


def read_label_map(path: Path) -> dict[str, str]:
    """Read a tab-separated ``source label → pseudo-phoneme`` table (``#`` starts a comment)."""
    mapping: dict[str, str] = {}
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise _fail(path, f"cannot read the label map ({error})") from None
    for number, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].rstrip()
        if not text.strip():
            continue
        parts = text.split("\t")
        if len(parts) != 2:
            raise _fail(path, f"line {number} must be 'label<TAB>class' ({line!r})")
        try:
            mapping[parts[0].strip()] = normalize_label(parts[1])
        except SynthesisError as error:
            raise _fail(path, f"line {number}: {error}") from None
    return mapping


def open_corpus(root: str | Path) -> Corpus:
    """Read and check ``root/manifest.json``; raises :class:`SynthesisError` on any problem."""
    root = Path(root)
    path = root / MANIFEST
    if not root.is_dir():
        raise SynthesisError(f"{root}: not a corpus folder (no such directory)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise _fail(root, f"not a corpus folder (no {MANIFEST})") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise _fail(path, f"unreadable manifest ({error})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT_NAME:
        raise _fail(path, f"not a {FORMAT_NAME} manifest (format={_get(data, 'format')!r})")
    if _get(data, "version") != FORMAT_VERSION:
        raise _fail(path, f"unsupported version ({_get(data, 'version')!r}; laughlab reads 1)")
    try:
        fps = check_fps(_require(data, "fps", (int, float), path))
    except SynthesisError as error:
        raise _fail(path, str(error)) from None
    channels = tuple(c["name"] for c in _require(data, "channels", list, path))
    subjects = tuple(_subject(s, path) for s in _require(data, "subjects", list, path))
    known = {s.id for s in subjects}
    entries = tuple(_entry(e, known, path) for e in _require(data, "episodes", list, path))
    label_map_file = data.get("label_map")
    label_map = read_label_map(root / label_map_file) if label_map_file else {}
    extra = {k: v for k, v in data.items() if k not in _KNOWN_KEYS}
    return Corpus(root, fps, channels, subjects, entries, label_map, extra)


_KNOWN_KEYS = {"format", "version", "fps", "channels", "subjects", "episodes", "label_map"}


def _get(data: object, key: str) -> object:
    return data.get(key) if isinstance(data, dict) else None


def _subject(data: object, path: Path) -> Subject:
    if not isinstance(data, dict):
        raise _fail(path, f"a subject must be an object ({data!r})")
    fapu = data.get("fapu_mm", {})
    if not isinstance(fapu, dict) or not all(isinstance(v, int | float) for v in fapu.values()):
        raise _fail(path, f"subject fapu_mm must map FAPU names to mm ({fapu!r})")
    return Subject(str(_require(data, "id", str, path)), str(data.get("sex", "unknown")), fapu)


def _entry(data: object, subjects: set[str], path: Path) -> EpisodeEntry:
    if not isinstance(data, dict):
        raise _fail(path, f"an episode must be an object ({data!r})")
    keys = ("id", "subject", "audio", "segmentation", "motion")
    episode, subject, audio, segmentation, motion = (
        str(_require(data, key, str, path)) for key in keys
    )
    if subject not in subjects:
        raise _fail(path, f"episode {episode!r} names an unknown subject ({subject!r})")
    intensity = data.get("intensity", 0.5)
    if not isinstance(intensity, int | float) or not 0 <= intensity <= 1:
        raise _fail(path, f"episode {episode!r}: intensity must be in [0, 1] ({intensity!r})")
    return EpisodeEntry(episode, subject, audio, segmentation, motion, float(intensity))


def read_segmentation(corpus: Corpus, entry: EpisodeEntry) -> LaughRequest:
    """An episode's pseudo-phonemes from its TextGrid, labels mapped by the corpus's table."""
    from synthesis.io.textgrid import read_intervals

    segmentation = corpus.root / entry.segmentation
    intervals = read_intervals(segmentation)
    mapped = [(start, end, corpus.label_map.get(label, label)) for start, end, label in intervals]
    try:
        return LaughRequest.from_intervals(mapped, intensity=entry.intensity)
    except SynthesisError as error:
        raise _fail(segmentation, str(error)) from None


def load_episode(corpus: Corpus, entry: EpisodeEntry) -> Episode:
    """Read one episode's segmentation, audio (→ Praat prosody) and motion."""
    from synthesis.prosody import prosody_from_file

    request = read_segmentation(corpus, entry)
    audio = corpus.root / entry.audio
    prosody, _ = fit_prosody(prosody_from_file(audio), request.duration)
    request = LaughRequest(request.phonemes, prosody=prosody, intensity=entry.intensity)
    motion = read_motion(corpus.root / entry.motion, fps=corpus.fps, channels=corpus.channels)
    expected = round(request.duration * corpus.fps)
    if abs(motion.n_frames - expected) > 1:
        raise _fail(
            corpus.root / entry.motion,
            f"motion has {motion.n_frames} frames but the segmentation needs {expected}",
        )
    return Episode(entry.id, entry.subject, request, motion, audio)


def read_motion(path: Path, *, fps: float, channels: tuple[str, ...]) -> Track:
    """Read a motion CSV (header ``time`` + channel names; one row per frame at ``fps``)."""
    try:
        with path.open(encoding="utf-8", newline="") as handle:
            rows = list(csv.reader(handle))
    except (OSError, UnicodeDecodeError) as error:
        raise _fail(path, f"cannot read motion ({error})") from None
    if not rows or rows[0][:1] != ["time"]:
        raise _fail(path, f"motion CSV must start with a 'time' column ({rows[:1]!r})")
    header = rows[0][1:]
    missing = [c for c in channels if c not in header]
    if missing:
        raise _fail(path, f"motion lacks channels {missing}")
    try:
        values = np.array([[float(v) for v in row[1:]] for row in rows[1:]], dtype=float)
    except ValueError as error:
        raise _fail(path, f"non-numeric motion value ({error})") from None
    if values.ndim != 2 or values.shape[1] != len(header):
        raise _fail(path, f"motion rows must have {len(header) + 1} fields")
    order = [header.index(c) for c in channels]
    try:
        return Track.from_names(
            fps, channels, [channel_unit(c) for c in channels], values[:, order]
        )
    except SynthesisError as error:
        raise _fail(path, str(error)) from None


def write_motion(path: Path, track: Track) -> None:
    """Write a motion CSV; rotations with 6 decimals, FAPs with 2 (well below tracker noise)."""
    decimals = [6 if c.unit == "rad" else 2 for c in track.channels]
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["time", *track.names])
        for i, row in enumerate(track.values):
            cells = [f"{v:.{d}f}" for v, d in zip(row, decimals, strict=True)]
            writer.writerow([f"{i / track.fps:.4f}", *cells])


def manifest_dict(
    *,
    fps: float,
    subjects: list[dict[str, Any]],
    episodes: list[dict[str, Any]],
    label_map: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The manifest of a corpus with laughlab's standard 33 motion channels."""
    channels = [{"name": c, "unit": channel_unit(c)} for c in MOTION_CHANNELS]
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "fps": fps,
        "channels": channels,
        "subjects": subjects,
        "episodes": episodes,
        "label_map": label_map,
        **(extra or {}),
    }
