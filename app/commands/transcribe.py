"""``laughlab transcribe WAV --out OUT.TextGrid|.json [--model M]``: a recording → a request."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from app.errors import CommandError

if TYPE_CHECKING:
    import numpy as np

OUTPUT_SUFFIXES = (".textgrid", ".json", ".lab")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "transcribe",
        help="transcribe a laugh recording into a laugh request",
        description=(
            "Segments a laugh recording (.wav, .flac; any rate, stereo mixed down) into the 14 "
            "pseudo-phonemes with the model's transcriber: Praat's intensity, pitch, voicing and "
            "formants with spectral features, decoded by a hidden semi-Markov model whose "
            "durations and transitions come from the training corpus. Writes a Praat TextGrid, "
            "an HTK .lab or a JSON request (which keeps the recording's prosody)."
        ),
    )
    parser.add_argument("input", type=Path, help="laugh recording (.wav, .flac)")
    parser.add_argument("--out", type=Path, required=True, help="output .TextGrid, .json or .lab")
    parser.add_argument(
        "--model", type=Path, help="model file from `laughlab train` (default: shipped)"
    )
    parser.add_argument("--intensity", type=float, help="the request's intensity (default 0.8)")
    parser.add_argument("--json", action="store_true", help="print a JSON summary line")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from synthesis.bundle import load_model_or_default
    from synthesis.io import RECORDING_SUFFIXES, write_request
    from synthesis.transcription import transcribe

    if args.out.suffix.lower() not in OUTPUT_SUFFIXES:
        raise CommandError(
            f"{args.out}: --out must end in .TextGrid, .json or .lab (got {args.out.suffix!r})"
        )
    if args.input.suffix.lower() not in RECORDING_SUFFIXES:
        raise CommandError(
            f"{args.input}: a recording must be .wav or .flac (got {args.input.suffix!r})"
        )
    if args.out.is_dir() or not args.out.parent.is_dir():
        raise CommandError(f"{args.out}: not a file in an existing folder")
    if args.intensity is not None and not 0.0 <= args.intensity <= 1.0:
        raise CommandError(f"--intensity={args.intensity!r} must be in [0, 1]")
    samples, rate = _read(args.input)
    transcriber = load_model_or_default(args.model).require_transcriber()
    started = time.perf_counter()
    request = transcribe(samples, rate, transcriber, intensity=_intensity(args))
    elapsed = time.perf_counter() - started
    write_request(request, args.out)
    counts: dict[str, int] = {}
    for phoneme in request.phonemes:
        counts[phoneme.label] = counts.get(phoneme.label, 0) + 1
    if args.json:
        summary = {
            "out": str(args.out),
            "seconds": round(request.duration, 3),
            "phonemes": len(request.phonemes),
            "counts": counts,
            "realtime_factor": round(request.duration / max(elapsed, 1e-9), 1),
        }
        print(json.dumps(summary, sort_keys=True))
    else:
        shown = ", ".join(f"{label} {n}" for label, n in sorted(counts.items()))
        print(
            f"wrote {args.out} ({len(request.phonemes)} pseudo-phonemes over "
            f"{request.duration:.2f} s: {shown})"
        )
    return 0


def _read(path: Path) -> tuple[np.ndarray, float]:
    from synthesis.audio import read_audio
    from synthesis.errors import SynthesisError
    from synthesis.transcription import check_recording

    samples, rate = read_audio(path)
    try:
        check_recording(samples, rate)
    except SynthesisError as error:
        raise SynthesisError(f"{path}: {error}") from None
    return samples, rate


def _intensity(args: argparse.Namespace) -> float:
    from synthesis.transcription.recording import DEFAULT_INTENSITY

    return DEFAULT_INTENSITY if args.intensity is None else float(args.intensity)
