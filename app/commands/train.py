"""``laughlab train --corpus DIR --out MODEL.npz``: fit every synthesis model on a corpus."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from app.errors import CommandError

BACKED_OFF_SHARE = 0.5
"""A phoneme whose fit takes at least this share from its pooled model is reported backed off."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "train",
        help="fit the lip/jaw, head/brow and body models and the transcriber on a corpus",
        description=(
            "Fits the lip/jaw contextual Gaussian models, builds the head/eyebrow segment "
            "library, fits the transcriber of laugh recordings (a hidden semi-Markov model) "
            "and stores them with the body PD gains in one model file (.npz, no pickles), for "
            "'laughlab synth --model'."
        ),
    )
    parser.add_argument("--corpus", type=Path, required=True, help="corpus folder")
    parser.add_argument("--out", type=Path, required=True, help="model file to write (.npz)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from synthesis.bundle import save_model, train_model
    from synthesis.corpus import open_corpus

    out: Path = args.out
    if out.suffix.lower() != ".npz":
        raise CommandError(f"--out must name a .npz file ({str(out)!r})")
    if out.is_dir():
        raise CommandError(f"--out is a folder, not a file ({str(out)!r})")
    started = time.perf_counter()
    # Opening the corpus first reports a bad folder before any progress bar is drawn.
    episodes = len(open_corpus(args.corpus).entries)
    with tqdm(total=episodes, unit="episode", desc="training", file=sys.stderr) as bar:

        def progress(done: int, total: int) -> None:
            bar.update(done - bar.n)

        model = train_model(args.corpus, progress=progress)
    save_model(model, out)
    elapsed = time.perf_counter() - started
    print(summary(model, out, elapsed))
    return 0


def summary(model: Any, out: Path, elapsed: float) -> str:
    """What was trained: episodes, frames per phoneme, backed-off phonemes, segments, time."""
    from synthesis.phonemes import PHONEMES

    lipjaw = model.lipjaw
    counts = {label: int(n) for label, n in zip(PHONEMES, lipjaw.counts_, strict=True)}
    backed_off = [
        f"{label} ({counts[label]} frames)"
        for label, weight in zip(PHONEMES, lipjaw.prior_weight_, strict=True)
        if weight >= BACKED_OFF_SHARE
    ]
    frames = ", ".join(f"{label} {n}" for label, n in counts.items())
    lines = [
        f"wrote {out}: {model.meta.get('episodes', '?')} episodes in {elapsed:.1f} s",
        f"lip/jaw frames per phoneme: {frames}",
        f"backed off to the pooled model: {', '.join(backed_off) or 'none'}",
        f"head/brow segments: {model.headbrow.n_segments}",
    ]
    if model.transcriber is not None:
        shift = model.transcriber.boundary_shift_ * 10
        lines.append(
            f"transcriber: {int(model.transcriber.counts_.sum())} frames (with changed copies); "
            f"silences start {shift[0]:.0f} ms and end {shift[1]:.0f} ms earlier than decoded"
        )
    return "\n".join(lines)
