"""``laughlab demo --headless`` end to end through the real console script, run twice.

The first run builds everything into one folder; the second finds its steps cached. One pair of
runs serves every check (it takes about a minute on a 2-core machine): the video has moving
pictures and sound, the contact sheet shows four different reactions, the database holds every
answer of the scripted participants, and the report has Table 1.
"""

from __future__ import annotations

import re
import sqlite3
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from app.demo.reactions import FPS, SIZE
from app.render.video import probe
from experiment.design import CONDITIONS, ITEMS
from experiment.storage import response_rows

LAUGHLAB = Path(sys.executable).parent / "laughlab"
PARTICIPANTS = 4
CACHED_STEPS = ("corpus", "model", "reactions")

pytestmark = pytest.mark.slow


@dataclass(frozen=True, slots=True)
class Run:
    out: Path
    stdout: str
    seconds: dict[str, float]
    """Each step's time, from the demo's progress lines."""


def _demo(out: Path) -> Run:
    done = subprocess.run(
        [str(LAUGHLAB), "demo", "--headless", "--out", str(out),
         "--participants", str(PARTICIPANTS)],
        capture_output=True, text=True, timeout=600, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    steps = re.findall(r"demo: (\w+) done in ([\d.]+) s", done.stderr)
    return Run(out, done.stdout, {name: float(seconds) for name, seconds in steps})


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Run, Run, dict[Path, int]]:
    """The first run, the second, and the first run's files with their modification times."""
    out = tmp_path_factory.mktemp("demo")
    first = _demo(out)
    written = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    return first, _demo(out), written


def _ffmpeg(video: Path, *arguments: str) -> bytes:
    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-i", str(video), *arguments, "-"]
    return subprocess.run(command, capture_output=True, check=True, timeout=120).stdout


def test_the_second_run_reuses_the_cached_steps(runs: tuple[Run, Run, dict[Path, int]]) -> None:
    first, second, written = runs
    assert set(first.seconds) == {*CACHED_STEPS, "study", "analysis"}
    for step in CACHED_STEPS:
        assert second.seconds[step] < 1.0, (step, second.seconds[step])
        assert second.seconds[step] < first.seconds[step]
    out = first.out
    for path in (out / "corpus" / "manifest.json", out / "model.npz", out / "reactions.mp4"):
        assert path.stat().st_mtime_ns == written[path], f"{path.name} was made again"
    for label in ("report", "table 1", "video", "images", "study database"):
        assert re.search(rf"^\s+{label}\s+{re.escape(str(out))}/", second.stdout, re.M), label


def test_the_video_moves_and_has_the_sound(runs: tuple[Run, Run, dict[Path, int]]) -> None:
    video = runs[0].out / "reactions.mp4"
    report = probe(video)
    assert re.search(rf"Video: h264.*{SIZE[0]}x{SIZE[1]}.*{FPS:g} fps", report)
    assert re.search(r"Audio: aac.*44100 Hz", report)
    width, height = 160, 90
    frames = np.frombuffer(
        _ffmpeg(video, "-vf", f"scale={width}:{height}", "-f", "rawvideo", "-pix_fmt", "rgb24"),
        dtype=np.uint8,
    ).reshape(-1, height, width, 3)
    seconds = len(frames) / FPS
    assert seconds > 10.0  # four conditions, each a few seconds
    assert frames.std(axis=(1, 2, 3)).min() > 10  # every frame shows the agent, none is blank
    motion = np.abs(np.diff(frames.astype(np.int16), axis=0)).mean(axis=(1, 2, 3))
    assert np.mean(motion > 0.05) > 0.5  # the agent moves most of the time
    rate = 16000
    sound = np.frombuffer(_ffmpeg(video, "-vn", "-ac", "1", "-ar", str(rate), "-f", "s16le"), "<i2")
    assert len(sound) / rate == pytest.approx(seconds, abs=0.5)
    loudness = np.sqrt(
        np.mean((sound[: len(sound) // 1600 * 1600] / 32768.0).reshape(-1, 1600) ** 2, axis=1)
    )
    assert np.mean(loudness > 0.01) > 0.1  # speech and laughs (17 % of it), not a silent track
    assert np.mean(loudness < 0.002) > 0.1  # and the pauses between them


def test_the_sheet_shows_four_different_reactions(runs: tuple[Run, Run, dict[Path, int]]) -> None:
    with Image.open(runs[0].out / "reactions.png") as image:
        sheet = np.asarray(image.convert("RGB")).astype(np.int16)
    width, height, gap = SIZE[0], SIZE[1], 4
    assert sheet.shape == (2 * height + 3 * gap, 2 * width + 3 * gap, 3)
    tiles = [
        sheet[gap + r * (height + gap) : gap + r * (height + gap) + height,
              gap + c * (width + gap) : gap + c * (width + gap) + width]
        for r in range(2) for c in range(2)
    ]  # fmt: skip
    for tile in tiles:
        assert tile.std() > 20  # the agent on its background, not a blank frame
    face = (slice(height // 5, 4 * height // 5), slice(width // 3, 2 * width // 3))
    for i in range(4):
        for j in range(i + 1, 4):
            difference = np.abs(tiles[i][face] - tiles[j][face]).mean()
            assert difference > 0.5, f"{CONDITIONS[i]} and {CONDITIONS[j]} look the same"


def test_the_database_holds_every_answer(runs: tuple[Run, Run, dict[Path, int]]) -> None:
    database = runs[0].out / "study.db"
    rows = response_rows(database)
    assert len(rows) == PARTICIPANTS * len(CONDITIONS) * len(ITEMS)
    participants = {row[0] for row in rows}
    assert len(participants) == PARTICIPANTS
    for participant in participants:
        theirs = [row for row in rows if row[0] == participant]
        assert sorted({row[1] for row in theirs}) == sorted(CONDITIONS)
    assert all(isinstance(row[3], int) and 1 <= row[3] <= 5 for row in rows)
    with sqlite3.connect(database) as connection:
        (sessions,) = connection.execute("SELECT count(*) FROM sessions").fetchone()
    assert sessions >= PARTICIPANTS
    csv_lines = (runs[0].out / "responses.csv").read_text(encoding="utf-8").splitlines()
    assert len(csv_lines) == len(rows) + 1


def test_the_report_has_table_1(runs: tuple[Run, Run, dict[Path, int]]) -> None:
    analysis = runs[0].out / "analysis"
    html = (analysis / "report.html").read_text(encoding="utf-8")
    assert "Table 1" in html
    for pair in ("SL-SS", "LL-LS", "SS-LL", "SS-LS", "SL-LS", "SL-LL"):
        assert pair in html
    table = (analysis / "table1.md").read_text(encoding="utf-8")
    rows = [line for line in table.splitlines() if re.match(r"\| (SL|LL|SS)-", line)]
    assert len(rows) == 6
    assert table in runs[1].stdout  # the demo prints Table 1 at its end
