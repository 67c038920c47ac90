"""``laughlab laugh-audio INPUT --out OUT.wav``: a laugh request rendered by the laughter voice."""

from __future__ import annotations

import argparse
from pathlib import Path

from app.commands.render import add_voice_options
from app.errors import CommandError


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "laugh-audio",
        help="synthesize the sound of a laugh request",
        description=(
            "Renders a laugh request (.TextGrid, .lab, Greta folder or .json) with laughlab's "
            "parametric laughter voice and writes a 16-bit WAV file."
        ),
    )
    parser.add_argument("input", type=Path, help="laugh request: .TextGrid, .lab, .json or folder")
    parser.add_argument("--out", type=Path, required=True, help="output .wav file")
    parser.add_argument("--wav", type=Path, help="recording whose prosody (Praat) drives the voice")
    parser.add_argument("--intensity", type=float, help="override the request's intensity (0-1)")
    parser.add_argument("--sample-rate", type=int, default=44100, help="output rate (Hz)")
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the natural contour (a request without prosody) and the voice's noise",
    )
    add_voice_options(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from synthesis.audio import write_wav
    from synthesis.io import read_request

    if args.out.suffix.lower() != ".wav":
        raise CommandError(f"{args.out}: --out must end in .wav (got {args.out.suffix!r})")
    if not 8000 <= args.sample_rate <= 192000:
        raise CommandError(f"--sample-rate={args.sample_rate} must be in 8000..192000")
    from app.render.inputs import transcriber_for

    # A recording is voiced anew from its transcription (its own sound: `render`, `play`).
    transcriber = transcriber_for(args.input, None)
    request = read_request(
        args.input, wav=args.wav, intensity=args.intensity, transcriber=transcriber
    )
    from synthesis.perform import perform  # after reading: bad input fails fast

    performance = perform(
        request,
        None,
        sample_rate=args.sample_rate,
        seed=args.seed,
        voice=args.voice,
        room=args.room,
    )
    write_wav(args.out, performance.voice(), args.sample_rate)
    print(f"wrote {args.out} ({request.duration:.2f} s, {len(request.phonemes)} phonemes)")
    return 0
