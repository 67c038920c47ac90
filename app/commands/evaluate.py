"""``laughlab evaluate --corpus DIR [--json]``: held-out objective scores against baselines."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "evaluate",
        help="held-out objective scores of the models against baselines",
        description=(
            "Leave-one-subject-out evaluation: lip/jaw RMSE and Pearson r of the contextual "
            "Gaussian models against baselines, head/eyebrow selection costs, on a "
            "simulated corpus the recovery of its hidden parameters, and the transcriber's "
            "frame accuracy and boundary F1 against an energy/pitch baseline: held-out "
            "subjects, a changed voice kept out of training, and espeak-ng's laughs."
        ),
    )
    parser.add_argument("--corpus", type=Path, required=True, help="corpus folder")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--no-transcription", action="store_true", help="leave out the transcriber's scores"
    )
    parser.set_defaults(func=run)


def _head_brow_evaluator() -> Callable[[Path], dict[str, Any]] | None:
    try:
        from synthesis.evaluation.headbrow import evaluate_headbrow
    except ImportError:  # the head/brow evaluation is optional
        return None
    return evaluate_headbrow


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from synthesis.corpus import open_corpus
    from synthesis.evaluation import evaluate_lipjaw

    corpus = open_corpus(args.corpus)  # a bad folder fails here, before any progress bar
    # Two passes over the episodes: statistics, then held-out prediction.
    total = 2 * len(corpus.entries)
    with tqdm(total=total, unit="episode", desc="lip/jaw", file=sys.stderr, leave=False) as bar:
        result = evaluate_lipjaw(corpus.root, progress=lambda _: bar.update(1))
    head_brow = _head_brow_evaluator()
    if head_brow is not None:
        result.update(head_brow(corpus.root))
    if not args.no_transcription:
        from synthesis.evaluation.transcription import evaluate_transcription

        with tqdm(
            total=len(corpus.entries), unit="episode", desc="transcription", file=sys.stderr
        ) as bar:
            result.update(
                evaluate_transcription(
                    corpus.root, external=espeak_laughs(), progress=lambda _: bar.update(1)
                )
            )
    if args.json:
        print(json.dumps(result, sort_keys=True))
    else:
        print(format_result(result))
    return 0


ESPEAK_LABELS = {
    "h": "fricative",
    "A:": "a",
    "a": "a",
    "@": "a",
    "E": "e",
    "oU": "o",
    "i:": "ic",
    "_": "silence",
    "_:": "silence",
}
"""espeak-ng's phonemes in its laughs, as pseudo-phonemes (the vowels approximately)."""

ESPEAK_LAUGHS = (
    ("ha, ha, ha, ha", "en", 170, 60),
    ("ha ha ha ha ha", "en+f3", 190, 80),
    ("heh heh heh", "en", 160, 50),
    ("ho ho ho, ho ho", "en+m3", 150, 35),
    ("hee hee hee hee", "en+f2", 200, 90),
    ("ha ha, ha ha ha", "en-us", 180, 70),
)
"""(text, voice, words per minute, pitch 0-99) of the espeak-ng laughs evaluated."""


def espeak_laughs() -> list[Any]:
    """espeak-ng saying laughs, labelled from its own phoneme timings (empty without it)."""
    from experiment.errors import ExperimentError
    from experiment.speech import synthesize_speech
    from synthesis.evaluation.transcription import labelled_recording

    items = []
    for text, voice, rate, pitch in ESPEAK_LAUGHS:
        try:
            speech = synthesize_speech(text, voice=voice, rate=rate, pitch=pitch)
        except ExperimentError:
            continue  # espeak-ng or this voice is missing here: scored on the rest
        intervals = [
            (p.start_s, p.end_s, ESPEAK_LABELS.get(p.label, "silence"))
            for p in speech.phonemes
            if p.end_s > p.start_s
        ]
        items.append(labelled_recording("espeak_ng", speech.samples, speech.sample_rate, intervals))
    return items


def _table(title: str, rows: dict[str, dict[str, Any]]) -> list[str]:
    columns = list(dict.fromkeys(key for row in rows.values() for key in row))
    width = max(len(name) for name in rows)
    lines = [title, f"  {'':<{width}}  " + "  ".join(f"{c:>14}" for c in columns)]
    for name, row in rows.items():
        cells = [_cell(row.get(c)) for c in columns]
        lines.append(f"  {name:<{width}}  " + "  ".join(f"{cell:>14}" for cell in cells))
    return lines


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return "-" if value is None else str(value)


def format_result(result: dict[str, Any]) -> str:
    """The evaluation as readable tables (one per part)."""
    lines: list[str] = []
    if "lip_jaw" in result:
        lines += _table("lip/jaw, leave-one-subject-out (RMSE in FAPU)", result["lip_jaw"])
    recovery = result.get("lip_jaw_recovery")
    if recovery:
        lines.append(
            f"lip/jaw parameter recovery: RMSE of the means {recovery['mean_rmse']:.2f} FAPU "
            f"({100 * recovery['relative']:.1f} % of their spread)"
        )
        per_phoneme = {
            label: {"frames": item["frames"], "mean_rmse": item["rmse"]}
            for label, item in recovery["phonemes"].items()
        }
        lines += _table("  per phoneme", per_phoneme)
    if "head_brow" in result:
        lines += _table("head/eyebrows, leave-one-subject-out", result["head_brow"])
    for name, scores in result.get("transcription", {}).items():
        rows = {
            decoder: {k: v for k, v in row.items() if k != "confusion"}
            for decoder, row in scores.items()
            if isinstance(row, dict)
        }
        lines += _table(f"transcription, {name.replace('_', ' ')}", rows)
    for key, value in result.items():
        if key not in ("lip_jaw", "lip_jaw_recovery", "head_brow", "transcription"):
            lines.append(f"{key}: {json.dumps(value, sort_keys=True)}")
    return "\n".join(lines)
