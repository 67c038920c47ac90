"""``laughlab render INPUT --out OUT.mp4|.png [--size WxH] [--agent female|male]``: the agent
rendered offscreen."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, cast

from app.errors import CommandError
from experiment.agent_style import AGENT_STYLES, DEFAULT_STYLE
from synthesis.voice.voices import VoiceName

if TYPE_CHECKING:
    from app.agent.pose import PoseTrack
    from app.render.camera import Camera
    from app.render.inputs import Playable
    from app.render.offscreen import OffscreenRenderer

SHEET_FRAMES = 8
"""Frames of a PNG contact sheet, evenly spread over the animation."""


def parse_size(text: str) -> tuple[int, int]:
    """``"1280x720"`` → ``(1280, 720)``; raises CommandError for anything else."""
    parts = text.lower().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise CommandError(f"--size must be WIDTHxHEIGHT, e.g. 1280x720 (got {text!r})") from None
    if not (16 <= width <= 7680 and 16 <= height <= 4320):
        raise CommandError(f"--size {text!r} must be between 16x16 and 7680x4320")
    return width, height


def add_render_scale_option(parser: argparse.ArgumentParser) -> None:
    """``--render-scale S``: the agent's internal resolution fixed (``play`` and ``run``)."""
    parser.add_argument(
        "--render-scale",
        type=float,
        metavar="S",
        help="draw the agent at S (0.25-1.0) of the window's resolution instead of adapting it"
        " to hold 60 fps (1.0: always full resolution)",
    )


def render_scale_of(args: argparse.Namespace) -> float | None:
    """The checked ``--render-scale`` (None: adaptive)."""
    from app.render.scaled import check_scale

    return None if args.render_scale is None else check_scale(args.render_scale)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "render",
        help="render an animation or laugh request to MP4 video or a PNG contact sheet",
        description=(
            "Renders the agent offscreen (EGL). INPUT is an animation (.json/.npz from "
            "'laughlab synth', a Greta .fap/.bap, a Live Link Face .csv capture, played at its "
            "own frame rate) or a laugh request (.json/.TextGrid/.lab/Greta folder), which is "
            "synthesized with the default model. --out X.mp4 writes H.264 with the laugh's "
            "sound; --out X.png writes a contact sheet of frames."
        ),
    )
    parser.add_argument("input", type=Path, help="animation file or laugh request")
    parser.add_argument("--out", type=Path, required=True, help="output .mp4 or .png")
    parser.add_argument("--size", default="1280x720", help="frame size WxH (default 1280x720)")
    parser.add_argument(
        "--view", choices=("front", "side", "three-quarter"), default="front", help="camera"
    )
    parser.add_argument("--samples", type=int, default=4, help="MSAA samples (0 = none)")
    add_performance_options(parser)
    parser.set_defaults(func=run)


def add_performance_options(parser: argparse.ArgumentParser) -> None:
    """``--model``, ``--seed``, ``--voice``, ``--room``: how a laugh request given as INPUT is
    performed."""
    parser.add_argument(
        "--model", type=Path, help="model file for a laugh request (default: shipped)"
    )
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the laugh's contour, voice and motion noise"
    )
    add_voice_options(parser)
    parser.add_argument(
        "--agent",
        choices=AGENT_STYLES,
        default=DEFAULT_STYLE,
        help="the agent's look (default female); a laugh request's voice follows it unless "
        "--voice is given",
    )
    # unset, the laughter voice is the agent's (see performance_voice)
    parser.set_defaults(voice=None)


def performance_voice(args: argparse.Namespace) -> VoiceName:
    """The laughter voice of a render or play: ``--voice``, else the one of ``--agent``."""
    return cast(VoiceName, args.voice or args.agent)


def add_voice_options(parser: argparse.ArgumentParser, *, room: bool = True) -> None:
    """``--voice`` (and ``--room``): the laughter voice a laugh request is performed with."""
    parser.add_argument(
        "--voice",
        choices=("female", "male"),
        default="female",
        help="the laughter voice: register of the natural contour the lips follow, tract length",
    )
    if room:
        parser.add_argument(
            "--room",
            choices=("small", "none"),
            default="small",
            help="heard in a small room (default), or dry for a room that adds its own",
        )


def run(args: argparse.Namespace) -> int:
    suffix = args.out.suffix.lower()
    if suffix not in {".mp4", ".png"}:
        raise CommandError(f"{args.out}: --out must end in .mp4 or .png (got {suffix!r})")
    if not 0 <= args.samples <= 16:
        raise CommandError(f"--samples={args.samples} must be in 0..16")
    size = parse_size(args.size)
    if suffix == ".mp4" and (size[0] % 2 or size[1] % 2):
        raise CommandError(f"--size {args.size}: H.264 video needs even width and height")
    _check_paths(args.input, args.out)
    from app.render.inputs import load_playable

    performance = load_playable(
        args.input, model=args.model, seed=args.seed, voice=performance_voice(args), room=args.room
    )
    if performance.animation.n_frames == 0:
        raise CommandError(f"{args.input}: the animation has no frames")
    from app.agent.model import build_agent
    from app.agent.pose import PoseTrack
    from app.render.camera import preset
    from app.render.offscreen import OffscreenRenderer

    model = build_agent(args.agent)
    track = PoseTrack(model, performance.animation)
    renderer = OffscreenRenderer(model, size, samples=args.samples)
    camera = preset(args.view)
    if suffix == ".png":
        _write_sheet(args.out, renderer, track, camera)
    else:
        try:
            _write_video(args.out, renderer, track, camera, performance)
        except OSError as error:  # ffmpeg failed: its reason, not its command line
            reason = str(error).split("FFMPEG COMMAND:")[0].strip() or "see its message above"
            raise CommandError(f"{args.out}: ffmpeg could not write the video ({reason})") from None
    print(f"wrote {args.out} ({track.n_frames} frames at {track.fps:g} fps, {size[0]}x{size[1]})")
    return 0


def _check_paths(source: Path, out: Path) -> None:
    """Refuse at once what would hang (a pipe as input) or fail after rendering (``--out``)."""
    if source.exists() and not (source.is_file() or source.is_dir()):
        raise CommandError(f"{source}: not a file or a folder (a pipe or a device?)")
    if out.is_dir():
        raise CommandError(f"{out}: is a folder; give --out a file name")
    if not out.parent.is_dir():
        raise CommandError(f"{out}: no such folder ({out.parent})")


def _write_sheet(path: Path, renderer: OffscreenRenderer, track: PoseTrack, camera: Camera) -> None:
    import numpy as np
    from PIL import Image

    from app.render.offscreen import contact_sheet

    count = min(SHEET_FRAMES, track.n_frames)
    frames = np.linspace(0, track.n_frames - 1, count).round().astype(int)
    images = [renderer.render(track.pose(int(f)), camera) for f in frames]
    Image.fromarray(contact_sheet(images, columns=4)).save(path)


def _write_video(
    path: Path,
    renderer: OffscreenRenderer,
    track: PoseTrack,
    camera: Camera,
    performance: Playable,
) -> None:
    from tqdm import tqdm

    from app.render.video import write_mp4

    frames = (
        renderer.render(track.pose(i), camera)
        for i in tqdm(range(track.n_frames), desc="render", unit="frame", leave=False)
    )
    write_mp4(
        path,
        frames,
        size=renderer.size,
        fps=track.fps,
        audio=performance.sound,
        sample_rate=performance.sample_rate,
        lossless_audio=performance.recorded,
    )
