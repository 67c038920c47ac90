"""``laughlab synth INPUT --out OUT``: a laugh request → an animation file (format by suffix)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

from app.commands.render import add_voice_options
from app.errors import CommandError

if TYPE_CHECKING:
    from synthesis.model import Animation


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "synth",
        help="synthesize a laugh's animation",
        description=(
            "Synthesizes the lips/jaw (contextual Gaussian models), head/eyebrows (segment "
            "concatenation) and torso/shoulders (PD control) of a laugh request and writes them "
            "as .json, .npz, Greta .fap/.bap, .bvh or ARKit .csv (chosen by OUT's suffix). "
            "An animation file as INPUT (a Live Link Face .csv capture, a .fap/.bap, .json/.npz) "
            "is converted to OUT's format instead."
        ),
    )
    parser.add_argument(
        "input",
        type=Path,
        help="laugh request (.TextGrid, .lab, .json, folder), recording (.wav, .flac) or animation",
    )
    parser.add_argument("--out", type=Path, required=True, help="output animation file")
    parser.add_argument("--wav", type=Path, help="recording whose prosody (Praat) drives the lips")
    parser.add_argument(
        "--model", type=Path, help="model file from `laughlab train` (default: shipped)"
    )
    parser.add_argument("--fps", type=float, default=25.0, help="frames per second (default 25)")
    parser.add_argument(
        "--selection",
        choices=("viterbi", "greedy"),
        default="viterbi",
        help="head/eyebrow segment choice: exact minimum (viterbi) or the paper's greedy pass",
    )
    parser.add_argument(
        "--smoother",
        choices=("articulatory", "boundary", "mlpg"),
        default="articulatory",
        help="lip/jaw trajectory: the class means followed by critically damped articulators "
        "(default), the means cross-faded at boundaries, or MLPG",
    )
    parser.add_argument("--intensity", type=float, help="override the request's intensity (0-1)")
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed of the natural contour (a request without prosody), the noise and idle motion",
    )
    parser.add_argument("--report", action="store_true", help="print a JSON report line")
    add_voice_options(parser, room=False)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from app.render.inputs import is_animation_file, transcriber_for
    from synthesis.bundle import load_model_or_default
    from synthesis.formats import EXPORT_SUFFIXES, read_animation, write_animation
    from synthesis.io import read_request
    from synthesis.model import check_fps
    from synthesis.perform import perform

    if args.out.suffix.lower() not in EXPORT_SUFFIXES:
        raise CommandError(
            f"{args.out}: unknown output format {args.out.suffix!r} "
            f"(use one of {', '.join(EXPORT_SUFFIXES)})"
        )
    check_fps(args.fps)
    if is_animation_file(args.input):  # a capture or another engine's file: converted as it is
        animation = read_animation(args.input)
        write_animation(animation, args.out)
        print(f"wrote {args.out} ({_written(animation, args.out)})")
        return 0
    transcriber = transcriber_for(args.input, args.model)
    request = read_request(
        args.input, wav=args.wav, intensity=args.intensity, transcriber=transcriber
    )
    performance = perform(
        request,
        load_model_or_default(args.model),
        fps=args.fps,
        sample_rate=None,
        selection=args.selection,
        smoother=args.smoother,
        seed=args.seed,
        voice=args.voice,
    )
    animation = performance.motion()
    write_animation(animation, args.out)
    if args.report and performance.report is not None:
        print(json.dumps(performance.report.to_dict()))
    else:
        print(f"wrote {args.out} ({_written(animation, args.out)})")
    return 0


def _written(animation: Animation, out: Path) -> str:
    """How the file holds the animation: Greta's files always play at 25 fps."""
    if out.suffix.lower() in (".fap", ".bap"):
        frames = round(animation.duration * 25.0)
        return f"{frames} frames at Greta's 25 fps, from {animation.fps:g} fps"
    return f"{animation.n_frames} frames at {animation.fps:g} fps"
