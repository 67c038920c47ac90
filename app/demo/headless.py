"""The headless demo: everything laughlab does, on the embedded default, into one folder.

Steps (each cached: a second run reuses what the first one wrote):

1. the simulated laughter corpus (``corpus/``);
2. a model trained on it (``model.npz``);
3. the agent's reactions in the four conditions, rendered into one MP4 with sound and a PNG
   contact sheet (``reactions.mp4``, ``reactions.png``);
4. a scripted study of 16 participants through the real session code (``study.db``,
   ``responses.csv``);
5. its analysis: Table 1 and the report (``analysis/``).
"""

from __future__ import annotations

import shutil
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from app.demo.studies import STUDY

PARTICIPANTS = 16


@dataclass(frozen=True, slots=True)
class DemoOutputs:
    """Where the demo put what a newcomer wants to open."""

    corpus: Path
    model: Path
    video: Path
    sheet: Path
    database: Path
    responses: Path
    report: Path
    table1: Path
    seconds: dict[str, float]


@contextmanager
def _step(name: str, seconds: dict[str, float]) -> Iterator[None]:
    started = time.perf_counter()
    print(f"demo: {name} ...", file=sys.stderr, flush=True)
    yield
    seconds[name] = round(time.perf_counter() - started, 2)
    print(f"demo: {name} done in {seconds[name]:.1f} s", file=sys.stderr, flush=True)


def _bar(total: int, desc: str, unit: str) -> tqdm:
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False)


def build_corpus(out: Path) -> Path:
    """The default simulated corpus in ``out/corpus`` (built once, atomically)."""
    from synthesis.corpus import simulate_corpus
    from synthesis.corpus.simulate import DEFAULT_EPISODES

    corpus = out / "corpus"
    if (corpus / "manifest.json").is_file():
        return corpus
    partial = out / "corpus.partial"
    shutil.rmtree(partial, ignore_errors=True)
    with _bar(DEFAULT_EPISODES, "corpus", "episode") as bar:
        simulate_corpus(partial, progress=lambda done, total: bar.update(1))
    partial.rename(corpus)
    return corpus


def train(corpus: Path, out: Path) -> Path:
    """A model trained on ``corpus`` in ``out/model.npz`` (trained once)."""
    from synthesis.bundle import save_model, train_model

    path = out / "model.npz"
    if path.is_file():
        return path
    with _bar(len(list((corpus / "episodes").glob("*.TextGrid"))), "train", "episode") as bar:
        model = train_model(corpus, progress=lambda done, total: bar.update(1))
    partial = out / "model.partial.npz"
    save_model(model, partial)
    partial.rename(path)
    return path


def run_study(out: Path, participants: int = PARTICIPANTS) -> tuple[Path, Path]:
    """Scripted participants through the real session code; their tidy responses CSV."""
    from experiment.config import load_config
    from experiment.simulate import simulate_study
    from experiment.speech import SpeechCache
    from experiment.storage import StudyDatabase, response_rows, write_responses_csv

    config = load_config(STUDY)
    database = out / "study.db"
    with (
        StudyDatabase(database, study=config.name) as db,
        _bar(participants, "study", "participant") as bar,
    ):
        simulate_study(
            config,
            db,
            participants,
            cache=SpeechCache(out / "speech-cache"),
            progress=lambda summary: bar.update(1),
        )
    responses = out / "responses.csv"
    write_responses_csv(response_rows(database), responses)
    return database, responses


def analyse(responses: Path, out: Path) -> tuple[Path, Path]:
    """Table 1 and the HTML report of the study in ``out/analysis``."""
    from analysis import analyze, read_responses, write_report

    folder = out / "analysis"
    study = analyze(read_responses(responses))
    write_report(study, folder, source=responses.name)
    return folder / "report.html", folder / "table1.md"


def run_headless(
    out: Path,
    *,
    participants: int = PARTICIPANTS,
    render: Callable[[Path, Path], tuple[Path, Path]] | None = None,
) -> DemoOutputs:
    """Run every step into ``out``; ``render(model, out)`` makes the video and sheet."""
    from app.demo.reactions import render_reactions

    out.mkdir(parents=True, exist_ok=True)
    seconds: dict[str, float] = {}
    with _step("corpus", seconds):
        corpus = build_corpus(out)
    with _step("model", seconds):
        model = train(corpus, out)
    with _step("reactions", seconds):
        video, sheet = (render or render_reactions)(model, out)
    with _step("study", seconds):
        database, responses = run_study(out, participants)
    with _step("analysis", seconds):
        report, table1 = analyse(responses, out)
    return DemoOutputs(corpus, model, video, sheet, database, responses, report, table1, seconds)
