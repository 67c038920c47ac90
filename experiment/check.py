"""Everything a session needs before its first trial, checked at once (``laughlab check``).

:func:`load_config` already refuses a malformed study file; :func:`check_study` then checks what
the file names: the agent's espeak-ng voice (unless every riddle part is recorded), the
recordings and their label files, the two reaction laughs, the scripted participants' voices
(for ``laughlab simulate``) and the study database: that it belongs to this study, that its
design has not changed, that laughlab may write to it, and who is in a session right now.
``laughlab run``, ``simulate`` and ``orders`` run the same checks before anything starts, so a
bad voice or laugh file is one line at once instead of a failure mid-session.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from experiment.config import StudyConfig
from experiment.errors import ExperimentError


def check_study(
    config: StudyConfig, *, database: Path | None = None, simulation: bool = False
) -> list[str]:
    """Check ``config`` and what it names; a line of report per part.

    Parameters
    ----------
    config : StudyConfig
    database : Path or None
        The study database to check too (None: none).
    simulation : bool
        Check the scripted participants' voices too.

    Returns
    -------
    list of str
        What was checked, one line each.

    Raises
    ------
    ExperimentError
        The first problem, in one line naming the file, the key and the value.
    """
    lines = [
        f"study {config.name} ({config.language}): {len(config.riddles)} riddles,"
        f" {len(config.items)} items, {len(config.orders.orders)} orders"
        + (f", {len(config.orders.assignment)} assigned" if config.orders.assignment else "")
    ]
    lines.append(_speech(config))
    lines.append(_laughs(config))
    if simulation:
        lines.append(_simulation_voices(config))
    if database is not None:
        lines.append(check_database(config, database))
    return lines


def _speech(config: StudyConfig) -> str:
    from experiment.speech import check_voice, load_recording

    recorded = 0
    for riddle in config.riddles:
        for part, audio, labels in (
            ("question", riddle.question_audio, riddle.question_labels),
            ("answer", riddle.answer_audio, riddle.answer_labels),
        ):
            if audio is None:
                continue
            try:
                speech = load_recording(audio, labels)
            except ExperimentError as error:
                raise ExperimentError(
                    f"{config.path}: riddle {riddle.id!r} {part}: {error}"
                ) from None
            if speech.duration_s <= 0:
                raise ExperimentError(
                    f"{config.path}: riddle {riddle.id!r} {part}: the recording is empty ({audio})"
                )
            recorded += 1
    parts = 2 * len(config.riddles)
    if recorded == parts:
        return f"speech: all {parts} riddle parts recorded"
    try:
        check_voice(config.voice.voice)
    except ExperimentError as error:
        raise ExperimentError(f"{config.path}: voice.voice: {error}") from None
    shown = f"{recorded} of {parts} riddle parts recorded, the others" if recorded else "riddles"
    return f"speech: {shown} spoken by espeak-ng voice {config.voice.voice}"


def _laughs(config: StudyConfig) -> str:
    from synthesis.errors import SynthesisError
    from synthesis.io import RECORDING_SUFFIXES, read_request

    described = []
    for key in ("speaks_laugh", "listens_laugh"):
        path = getattr(config.agent, key)
        try:
            if Path(path).suffix.lower() in RECORDING_SUFFIXES:
                described.append(_recorded_laugh(Path(path)))
                continue
            request = read_request(path)
        except SynthesisError as error:
            raise ExperimentError(f"{config.path}: agent.{key}: {error}") from None
        described.append(f"{Path(path).name} ({request.duration:.2f} s)")
    return "reactions: " + ", ".join(described)


def _recorded_laugh(path: Path) -> str:
    """A recorded reaction laugh, read as the session will (transcribed by the shipped model)."""
    from synthesis.bundle import default_model
    from synthesis.io import read_recording

    recording = read_recording(path, transcriber=default_model().transcriber)
    duration = recording.request.duration
    return f"{path.name} (recorded, {duration:.2f} s, sha256 {recording.sha256[:12]})"


def _simulation_voices(config: StudyConfig) -> str:
    from experiment.speech import check_voice

    for voice in config.simulation.voices:
        try:
            check_voice(voice)
        except ExperimentError as error:
            raise ExperimentError(f"{config.path}: simulation.voices: {error}") from None
    return f"simulation: {len(config.simulation.voices)} espeak-ng voices"


def check_database(config: StudyConfig, path: Path) -> str:
    """The study database as a session would find it (read only; a missing one is new)."""
    from experiment.storage import (
        SCHEMA_VERSION,
        Lease,
        design_problem_in,
        read_only,
        write_protection,
    )

    if not path.exists():
        if not path.parent.is_dir():
            raise ExperimentError(f"{path}: no such folder ({path.parent})")
        if not os.access(path.parent, os.W_OK | os.X_OK):
            raise ExperimentError(f"{path}: its folder is not writable ({path.parent})")
        return f"database {path}: new (created at the first session, owner-only)"
    info = path.stat()
    if not stat.S_ISREG(info.st_mode) or info.st_size == 0:
        raise ExperimentError(f"{path}: not a study database (a folder, or an empty file)")
    problem = write_protection(path, info)
    if problem is not None:
        raise ExperimentError(problem)
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise ExperimentError(
            f"{path}: its folder is not writable, and SQLite keeps the database's -wal and -shm"
            " files beside it: no session can run there (export and analyze can read it)"
        )
    with read_only(path) as connection:
        try:
            meta = dict(connection.execute("SELECT key, value FROM meta").fetchall())
            if meta.get("study") != config.name:
                raise ExperimentError(
                    f"{path}: belongs to study {meta.get('study')!r}, not {config.name!r}"
                )
            if meta.get("schema") not in ("1", str(SCHEMA_VERSION)):
                raise ExperimentError(f"{path}: unknown database schema ({meta.get('schema')})")
            problem = design_problem_in(connection, path, config)
            if problem is not None:
                raise ExperimentError(problem)
            total, finished = connection.execute(
                "SELECT COUNT(*), COUNT(finished_at) FROM participants"
            ).fetchone()
            leases = (
                connection.execute(
                    "SELECT participant, token, host, boot, pid, pid_start, session,"
                    " acquired_at, renewed_at FROM leases"
                ).fetchall()
                if meta.get("schema") == str(SCHEMA_VERSION)
                else []
            )
        except ExperimentError:
            raise
        except Exception as error:  # sqlite3.Error: not a study database
            raise ExperimentError(f"{path}: not a laughlab study database ({error})") from None
    running = [Lease(*row).participant for row in leases if Lease(*row).alive()]
    now = f", in a session now: {', '.join(running)}" if running else ""
    return f"database {path}: {total} participants ({finished} finished{now}), design unchanged"
