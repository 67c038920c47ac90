"""MP4 export: H.264 frames at the animation's rate with the laugh's sound muxed in sync."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from app.errors import CommandError


def write_mp4(
    path: Path,
    frames: Iterable[np.ndarray],
    *,
    size: tuple[int, int],
    fps: float,
    audio: np.ndarray | None = None,
    sample_rate: int = 44100,
    lossless_audio: bool = False,
) -> None:
    """Encode RGB frames [shape=(H, W, 3)] to ``path``; ``audio`` (mono, t = 0 at frame 0) is
    muxed as AAC and cut to the video's length.

    ``lossless_audio`` muxes ALAC instead (Apple Lossless, in MP4 since 2011), whole: the samples
    come back exactly (a recording played by the agent is the recording, sample for sample).
    """
    import imageio_ffmpeg

    from synthesis.audio import write_wav

    if size[0] % 2 or size[1] % 2:
        raise CommandError(f"video size {size[0]}x{size[1]} must have even width and height")
    with tempfile.TemporaryDirectory() as folder:
        audio_path = None
        if audio is not None:
            audio_path = str(Path(folder) / "laugh.wav")
            write_wav(
                Path(audio_path),
                np.asarray(audio, dtype=float),
                sample_rate,
                sample_format="float32" if lossless_audio else "int16",
            )
        options = ["-crf", "18", "-preset", "veryfast"]
        if lossless_audio and audio_path:
            # ALAC's 24-bit samples hold a 16- or 24-bit recording exactly; -shortest would cut
            # it at a 4096-sample packet, so the whole recording is kept.
            options += ["-sample_fmt", "s32p"]
        else:
            options += ["-shortest"]
        writer = imageio_ffmpeg.write_frames(
            str(path),
            size,
            fps=fps,
            codec="libx264",
            pix_fmt_out="yuv420p",
            quality=None,
            bitrate=None,
            macro_block_size=2,
            audio_path=audio_path,
            audio_codec=("alac" if lossless_audio else "aac") if audio_path else None,
            output_params=options,
            ffmpeg_log_level="error",
        )
        log = Path(folder) / "ffmpeg.log"
        try:
            with _child_stderr_to(log):
                writer.send(None)  # starts ffmpeg, whose messages go to the log
            for frame in frames:
                writer.send(np.ascontiguousarray(frame))
            writer.close()
        except (OSError, RuntimeError) as error:
            raise OSError(_last_line(log) or str(error).split("FFMPEG COMMAND:")[0]) from None


@contextlib.contextmanager
def _child_stderr_to(path: Path) -> Iterator[None]:
    """Point this process's stderr at ``path`` while a child starts, so that the child keeps
    writing there and the terminal shows only laughlab's own one-line message."""
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        with path.open("wb") as handle:
            os.dup2(handle.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _last_line(path: Path) -> str:
    try:
        lines = path.read_text(errors="replace").strip().splitlines()
    except OSError:
        return ""
    return lines[-1].strip() if lines else ""


def probe(path: Path) -> str:
    """ffmpeg's description of a media file (its ``-i`` report), for checks and tests."""
    import subprocess

    import imageio_ffmpeg

    result = subprocess.run(
        [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path)],
        capture_output=True,
        text=True,
        check=False,
    )
    return result.stderr
