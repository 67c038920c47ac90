"""``laughlab demo``: the main job on the embedded default.

Builds (or reuses) the simulated corpus, prints its summary and synthesizes one laugh's sound.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from synthesis.resources import ASSETS

DEFAULT_OUT = Path("out/demo")
DEMO_LAUGH = ASSETS / "laughs" / "demo-laugh.json"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "demo",
        help="run the main job on the embedded default",
        description="Simulates the default corpus (cached), summarises it, voices a laugh.",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from app.commands.corpus import format_info
    from synthesis.audio import write_wav
    from synthesis.corpus import corpus_info, simulate_corpus
    from synthesis.corpus.simulate import DEFAULT_EPISODES
    from synthesis.io import read_request
    from synthesis.voice import synthesize_laugh

    out: Path = args.out
    corpus = out / "corpus"
    if (corpus / "manifest.json").is_file():
        print(f"reusing the simulated corpus in {corpus}")
    else:
        partial = out / "corpus.partial"
        if partial.exists():
            import shutil

            shutil.rmtree(partial)
        started = time.perf_counter()
        with tqdm(total=DEFAULT_EPISODES, unit="episode", desc="corpus", file=sys.stderr) as bar:
            simulate_corpus(partial, progress=lambda done, total: bar.update(1))
        partial.rename(corpus)
        print(f"simulated the default corpus in {time.perf_counter() - started:.1f} s: {corpus}")
    info = corpus_info(corpus)
    print(format_info(info))
    (out / "corpus-info.json").write_text(json.dumps(info, indent=1) + "\n", encoding="utf-8")
    request = read_request(DEMO_LAUGH)
    wav = out / "laugh.wav"
    write_wav(wav, synthesize_laugh(request, sample_rate=44100, seed=0), 44100)
    print(f"laugh sound ({request.duration:.2f} s, {len(request.phonemes)} phonemes): {wav}")
    return 0
