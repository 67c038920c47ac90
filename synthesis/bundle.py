"""The model file: every trained part of the synthesizer in one ``.npz``, without pickles.

Layout
------
``format``
    The string ``laughlab-model``; a file without it is not a laughlab model.
``version``
    :data:`BUNDLE_VERSION`; another version is refused with a message naming it.
``meta``
    A JSON object (what was trained on, how many episodes): informative only.
``<section>/<name>``
    The arrays of one part: ``lipjaw/...`` (:meth:`LipJawModel.to_arrays`), ``headbrow/...``
    (:meth:`SegmentLibrary.to_arrays`), ``body/...`` (the torso/shoulder PD gains),
    ``transcriber/...`` (:meth:`Transcriber.to_arrays`; optional: model files written before
    laughlab transcribed recordings load without it).

Only numbers and fixed-width strings are stored, and files are read with
``allow_pickle=False``: loading a model can never run code. Corrupt, truncated or foreign files
raise :class:`SynthesisError` naming the file and the problem.
"""

from __future__ import annotations

import functools
import json
import os
import tempfile
import zipfile
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from synthesis.body.gains import DEFAULT_GAINS, PDGains
from synthesis.corpus.format import Corpus
from synthesis.errors import SynthesisError
from synthesis.headbrow.library import SegmentLibrary
from synthesis.lipjaw.model import LipJawModel
from synthesis.resources import ASSETS
from synthesis.transcription.model import Transcriber

BUNDLE_FORMAT = "laughlab-model"
BUNDLE_VERSION = 1
DEFAULT_MODEL = ASSETS / "models" / "default.npz"
SECTIONS = ("lipjaw", "headbrow", "body")
"""Sections every model file has; ``transcriber`` is optional."""

Sections = dict[str, dict[str, np.ndarray]]
T = TypeVar("T")


def _check_arrays(sections: Mapping[str, Mapping[str, np.ndarray]]) -> dict[str, np.ndarray]:
    flat: dict[str, np.ndarray] = {}
    for section, arrays in sections.items():
        if not section or "/" in section:
            raise SynthesisError(f"section name {section!r} must be non-empty, without '/'")
        for name, value in arrays.items():
            array = np.asarray(value)
            if array.dtype.kind not in "biufcUS":
                raise SynthesisError(
                    f"array {section}/{name} has dtype {array.dtype}; only numbers and strings "
                    "can be stored without pickles"
                )
            flat[f"{section}/{name}"] = array
    return flat


def save_bundle(
    path: str | Path, sections: Mapping[str, Mapping[str, np.ndarray]], meta: Mapping[str, Any]
) -> Path:
    """Write ``sections`` and ``meta`` to ``path`` (atomically: a crash leaves no half file).

    Parameters
    ----------
    path : str or Path
        The file to write (``.npz`` by convention; the name is used as given).
    sections : mapping of section name → mapping of array name → np.ndarray
    meta : mapping
        JSON-serialisable information about the model.
    """
    path = Path(path)
    flat = _check_arrays(sections)
    try:
        meta_text = json.dumps(dict(meta), sort_keys=True)
    except (TypeError, ValueError) as error:
        raise SynthesisError(f"model meta is not JSON-serialisable ({error})") from None
    header = {
        "format": np.array(BUNDLE_FORMAT),
        "version": np.array(BUNDLE_VERSION),
        "meta": np.array(meta_text),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as file:
            np.savez_compressed(file, allow_pickle=False, **header, **flat)
        # mkstemp creates the file private (0600); a model file is meant to be shared.
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path


def _read_all(path: Path) -> dict[str, np.ndarray]:
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            # An .npy file: np.load returns a bare array.
            raise SynthesisError(f"{path}: not a laughlab model file (a bare array)")
        with data:
            # Members are decompressed lazily: read them all here, so damage shows up now.
            return {key: np.asarray(data[key]) for key in data.files}
    except FileNotFoundError:
        raise SynthesisError(f"{path}: no such model file") from None
    except IsADirectoryError:
        raise SynthesisError(f"{path}: is a folder, not a model file") from None
    except (zipfile.BadZipFile, zlib.error, EOFError) as error:
        raise SynthesisError(f"{path}: corrupt or truncated model file ({error})") from None
    except SynthesisError:
        raise
    except (OSError, ValueError) as error:
        raise SynthesisError(f"{path}: not a laughlab model file ({error})") from None


def load_bundle(path: str | Path) -> tuple[Sections, dict[str, Any]]:
    """Read a model file: its sections (``{section: {name: array}}``) and its meta.

    Raises
    ------
    SynthesisError
        For a missing, corrupt, truncated or foreign file, or another format version.
    """
    path = Path(path)
    arrays = _read_all(path)
    kind = str(arrays["format"]) if "format" in arrays else None
    if kind != BUNDLE_FORMAT:
        raise SynthesisError(f"{path}: not a laughlab model file (format={kind!r})")
    version = arrays.get("version")
    if version is None or version.shape != () or version.dtype.kind not in "iu":
        raise SynthesisError(f"{path}: model file has no valid version ({version!r})")
    if int(version) != BUNDLE_VERSION:
        raise SynthesisError(
            f"{path}: model file version {int(version)} is not supported "
            f"(laughlab reads {BUNDLE_VERSION}; retrain with 'laughlab train')"
        )
    try:
        meta = json.loads(str(arrays.get("meta", "{}")))
    except json.JSONDecodeError as error:
        raise SynthesisError(f"{path}: model meta is not JSON ({error})") from None
    if not isinstance(meta, dict):
        raise SynthesisError(f"{path}: model meta must be a JSON object ({meta!r})")
    sections: Sections = {}
    for key, value in arrays.items():
        if "/" in key:
            section, name = key.split("/", 1)
            sections.setdefault(section, {})[name] = value
    return sections, meta


@dataclass(frozen=True, slots=True)
class LaughModel:
    """Everything the realizer needs: lip/jaw CGMs, head/brow segment library, body PD gains;
    and the transcriber that reads laugh recordings.

    Attributes
    ----------
    lipjaw : LipJawModel
    headbrow : SegmentLibrary
    body : PDGains
        The torso/shoulder PD gains of :mod:`synthesis.body`.
    meta : dict
        What the model was trained on (informative).
    transcriber : Transcriber or None
        None for a model file from before transcription (:meth:`require_transcriber`).
    """

    lipjaw: LipJawModel
    headbrow: SegmentLibrary
    body: PDGains
    meta: Mapping[str, Any] = field(default_factory=dict)
    transcriber: Transcriber | None = None

    def __post_init__(self) -> None:
        parts = (
            ("lipjaw", self.lipjaw, LipJawModel),
            ("headbrow", self.headbrow, SegmentLibrary),
            ("body", self.body, PDGains),
        )
        for name, value, kind in parts:
            if not isinstance(value, kind):
                raise SynthesisError(f"LaughModel.{name} must be a {kind.__name__}, got {value!r}")
        if self.transcriber is not None and not isinstance(self.transcriber, Transcriber):
            raise SynthesisError(
                f"LaughModel.transcriber must be a Transcriber, got {self.transcriber!r}"
            )

    def require_transcriber(self) -> Transcriber:
        """The transcriber; :class:`SynthesisError` for a model trained without one."""
        if self.transcriber is None:
            raise SynthesisError(
                "the model has no transcriber (trained before laughlab transcribed recordings; "
                "retrain it with 'laughlab train')"
            )
        return self.transcriber


def _corpus_meta(corpus: Corpus, episodes: int) -> dict[str, Any]:
    # The folder's name only: a model file must not carry the trainer's absolute paths.
    meta: dict[str, Any] = {
        "corpus": corpus.root.name,
        "episodes": episodes,
        "subjects": len(corpus.subjects),
    }
    simulated = corpus.extra.get("simulated")
    if isinstance(simulated, dict):
        meta["simulated"] = {k: v for k, v in simulated.items() if k in ("generator", "seed")}
    return meta


def train_model(
    corpus_dir: str | Path, *, progress: Callable[[int, int], None] | None = None
) -> LaughModel:
    """Fit every part of the synthesizer on a corpus, in one streaming pass over its episodes.

    Parameters
    ----------
    corpus_dir : str or Path
        A corpus in laughlab's format (``docs/corpus-format.md``).
    progress : callable (done, total) or None
        Called after each episode.
    """
    from synthesis.corpus import open_corpus
    from synthesis.headbrow import build_library
    from synthesis.lipjaw import fit_cgm
    from synthesis.lipjaw.model import accumulate
    from synthesis.transcription import TranscriberStatistics
    from synthesis.transcription.training import (
        AUGMENTED_COPIES,
        calibration_sample,
        episode_features,
    )

    corpus = open_corpus(corpus_dir)
    template = LipJawModel()
    stats = template.new_statistics()
    heard = TranscriberStatistics.empty()
    recordings = []
    total = len(corpus.entries)

    def stream() -> Any:
        for done, episode in enumerate(corpus.episodes(), start=1):
            accumulate(stats, episode, context=template.context)
            labelled = episode_features(episode, copies=AUGMENTED_COPIES)
            for features, segments in labelled:
                heard.add(features, segments)
            recordings.append(labelled[0])
            yield episode
            if progress is not None:
                progress(done, total)

    library = build_library(stream())
    lipjaw = fit_cgm(
        stats,
        ridge=template.ridge,
        prior_frames=template.prior_frames,
        context=template.context,
        boundary_seconds=template.boundary_seconds,
    )
    transcriber = Transcriber().fit(heard).calibrate(calibration_sample(recordings))
    meta = _corpus_meta(corpus, total)
    return LaughModel(lipjaw, library, DEFAULT_GAINS, meta, transcriber=transcriber)


def save_model(model: LaughModel, path: str | Path) -> Path:
    """Write ``model`` to ``path`` as a model file (see the module docstring)."""
    sections = {
        "lipjaw": model.lipjaw.to_arrays(),
        "headbrow": model.headbrow.to_arrays(),
        "body": model.body.to_arrays(),
    }
    if model.transcriber is not None:
        sections["transcriber"] = model.transcriber.to_arrays()
    return save_bundle(path, sections, model.meta)


def load_model(path: str | Path) -> LaughModel:
    """Read a model file written by :func:`save_model` (or ``laughlab train``).

    Raises
    ------
    SynthesisError
        Naming the file, for a missing, corrupt, truncated, foreign or inconsistent file.
    """
    path = Path(path)
    sections, meta = load_bundle(path)
    missing = [name for name in SECTIONS if name not in sections]
    if missing:
        raise SynthesisError(f"{path}: model file lacks sections {missing}")
    return LaughModel(
        _section(path, "lipjaw", LipJawModel.from_arrays, sections),
        _section(path, "headbrow", SegmentLibrary.from_arrays, sections),
        _section(path, "body", PDGains.from_arrays, sections),
        meta=meta,
        transcriber=(
            _section(path, "transcriber", Transcriber.from_arrays, sections)
            if "transcriber" in sections
            else None
        ),
    )


def _section(
    path: Path, name: str, read: Callable[[dict[str, np.ndarray]], T], sections: Sections
) -> T:
    try:
        return read(sections[name])
    except (ValueError, TypeError, KeyError, IndexError) as error:
        # SynthesisError is a ValueError; the others come from malformed arrays.
        raise SynthesisError(f"{path}: {name} section: {error}") from None


@functools.cache
def _cached_default(path: Path) -> LaughModel:
    return load_model(path)


def default_model() -> LaughModel:
    """The shipped model (``assets/models/default.npz``), read once per process."""
    if not DEFAULT_MODEL.is_file():
        raise SynthesisError(
            f"{DEFAULT_MODEL.name}: the default model is missing from assets/models "
            "(rebuild it with 'laughlab train --corpus DIR --out assets/models/default.npz')"
        )
    return _cached_default(DEFAULT_MODEL)


def load_model_or_default(path: str | Path | None) -> LaughModel:
    """The model in ``path``, or the shipped default model when ``path`` is None.

    For the edges of the program (the commands, the desktop): the synthesis functions take a
    model as a required argument and never read one themselves.
    """
    return default_model() if path is None else load_model(Path(path))
