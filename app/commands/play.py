"""``laughlab play INPUT``: the agent performs an animation in a window, with its sound."""

from __future__ import annotations

import argparse
from pathlib import Path

from app.commands.render import (
    add_performance_options,
    add_render_scale_option,
    parse_size,
    performance_voice,
    render_scale_of,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "play",
        help="play an animation or laugh request in a window, with its sound",
        description=(
            "Opens a window and plays INPUT (an animation file, a Live Link Face .csv capture "
            "included, or a laugh request, synthesized with the default model). The sound's "
            "playback position is the clock, so the lips stay on the sound. Esc quits."
        ),
    )
    parser.add_argument("input", type=Path, help="animation file or laugh request")
    parser.add_argument("--size", default="1280x720", help="window size WxH")
    parser.add_argument("--fullscreen", action="store_true", help="fill the primary monitor")
    parser.add_argument(
        "--view", choices=("front", "side", "three-quarter"), default="front", help="camera"
    )
    parser.add_argument("--mute", action="store_true", help="no sound (the wall clock drives)")
    add_render_scale_option(parser)
    add_performance_options(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    size = parse_size(args.size)
    render_scale = render_scale_of(args)
    from app.agent.model import build_agent
    from app.agent.pose import PoseTrack
    from app.render.camera import preset
    from app.render.clock import AudioClock, Clock, WallClock
    from app.render.inputs import load_playable
    from app.render.window import Window, WindowOptions, play

    performance = load_playable(
        args.input, model=args.model, seed=args.seed, voice=performance_voice(args), room=args.room
    )
    model = build_agent(args.agent)
    track = PoseTrack(model, performance.animation)
    options = WindowOptions(size=size, fullscreen=args.fullscreen, render_scale=render_scale)
    window = Window(model, options)
    sound = None if args.mute else performance.sound
    audio: AudioClock | None = None
    clock: Clock
    try:
        if sound is not None:
            audio = AudioClock(sound, performance.sample_rate)
            clock = audio
        else:
            clock = WallClock()
        drawn = play(window, track, clock, preset(args.view))
    finally:
        if audio is not None:
            audio.close()
        window.close()
    print(f"played {track.duration:.2f} s ({drawn} frames drawn)")
    return 0
