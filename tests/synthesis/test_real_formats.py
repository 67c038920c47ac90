"""Files other tools wrote (``../shared/real-formats``, see its SOURCES.md) behave as SOURCES.md
expects: Greta's laugh folders synthesize (all but the one whose prosody is cut short), speech
TextGrids and HTK labels are refused in one line naming where, Greta's .fap/.bap files read with
Greta's numbering and are written back token for token, Live Link Face timecodes are read and
written token for token. Skipped where the folder is absent; ``test_format_conventions.py``
checks the same conventions on fixtures of its own."""

from __future__ import annotations

import csv
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from other_readers import blender_bvh, greta_frames

from synthesis import SynthesisError, SynthesisWarning, read_request
from synthesis.formats import read_animation, write_animation
from synthesis.formats.arkit import COLUMNS, timecode
from synthesis.formats.mpeg4 import ANGLE_UNIT, BAP_CHANNELS

REAL = Path(__file__).resolve().parents[2].parent / "shared" / "real-formats"
LAUGHLAB = Path(sys.executable).parent / "laughlab"

pytestmark = pytest.mark.skipif(not REAL.is_dir(), reason=f"no real files at {REAL}")


def _files(folder: str) -> list[Path]:
    return sorted((REAL / folder).iterdir()) if REAL.is_dir() else []


def _laughlab(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [str(LAUGHLAB), *args], capture_output=True, text=True, timeout=300, check=False
    )


# --- Greta laugh folders ----------------------------------------------------------------------

GRETA_LAUGHS = {
    "CarolineSt41": "",
    "CarolineSt24": "dropped 3 phoneme(s) of 0 frames, as Greta does (positions 19, 25, 138)",
    "CarolineSt22": "",
    "CarolineSt6": "dropped 1 phoneme(s) of 0 frames, as Greta does (positions 1)",
    "1_170846_183622": "prosody padded by 0.050 s",
    "1_79609_81496": "prosody padded by 0.040 s",
    "4_650876_662210": "prosody padded by 0.090 s",
    "4_668629_676815": "prosody padded by 0.060 s",
}


@pytest.mark.slow
@pytest.mark.parametrize(("name", "warning"), GRETA_LAUGHS.items())
def test_greta_laugh_folders_synthesize(tmp_path: Path, name: str, warning: str) -> None:
    out = tmp_path / "laugh.fap"
    result = _laughlab("synth", str(REAL / "greta_laugh" / name), "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert (warning in result.stderr) if warning else not result.stderr
    frames = greta_frames(out)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SynthesisWarning)  # the warnings checked above
        duration = read_request(REAL / "greta_laugh" / name).duration
    assert len(frames) == round(duration * 25)
    assert 3 in frames[len(frames) // 2][1]  # open_jaw is FAP 3


def test_greta_laugh_folder_with_prosody_cut_short_is_refused() -> None:
    result = _laughlab("synth", str(REAL / "greta_laugh" / "4_422890_427542"), "--out", "x.fap")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert "prosody covers 1.180 s but the phonemes last 4.720 s" in result.stderr


# --- speech TextGrids and HTK labels: refused in one line ------------------------------------


@pytest.mark.parametrize("path", _files("textgrid"), ids=lambda p: p.name)
def test_speech_textgrids_are_refused_naming_tier_and_interval(path: Path) -> None:
    with pytest.raises(SynthesisError) as error:
        read_request(path)
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: tier 1 (")
    if path.name == "empty_textgrid.TextGrid":
        assert message.endswith("tier 1 ('words') has no intervals")
    else:
        assert "intervals [" in message
        assert "unknown pseudo-phoneme label" in message


def test_textgrid_errors_use_praats_interval_numbers() -> None:
    with pytest.raises(SynthesisError, match=r"tier 1 \('phone'\): intervals \[2\] \(0\.3154"):
        read_request(REAL / "textgrid" / "mary.TextGrid")
    # UTF-16 with a BOM, long form, -0 times: the same interval
    with pytest.raises(SynthesisError, match=r"tier 1 \('phone'\): intervals \[2\] \(0\.3154"):
        read_request(REAL / "textgrid" / "mary_longfile_with_negative_zero.TextGrid")
    # ELAN style: the first interval starts at 0.0125 s, the time before it is silence
    with pytest.raises(SynthesisError, match=r"intervals \[2\] \(0\.0647-0\.0844 s\).*\('B'\)"):
        read_request(REAL / "textgrid" / "bobby_phones_elan.TextGrid")


@pytest.mark.parametrize("path", _files("htk"), ids=lambda p: p.name)
def test_speech_htk_labels_are_refused_naming_the_line(path: Path) -> None:
    result = _laughlab("synth", str(path), "--out", "x.json")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1
    assert f"{path}: line 1 (0.0000-" in result.stderr
    assert "unknown pseudo-phoneme label" in result.stderr


def test_htk_label_in_seconds_is_read_in_seconds() -> None:
    with pytest.raises(SynthesisError, match=r"line 1 \(0\.0000-0\.3125 s\)"):
        read_request(REAL / "htk" / "BASIC5000_0619_head_sec.lab")


# --- Greta's .fap and .bap files -----------------------------------------------------------


def test_greta_fap_numbering() -> None:
    animation = read_animation(REAL / "greta_fap" / "AU Interpolation_1131.fap")
    assert animation.names == (
        "close_t_l_eyelid",
        "close_t_r_eyelid",
        "close_b_l_eyelid",
        "close_b_r_eyelid",
    )
    np.testing.assert_array_equal(animation.values, [[626, 626, 133, 133]])
    assert read_animation(REAL / "greta_fap" / "UniqueId_214.fap").names == ("viseme",)


@pytest.mark.parametrize("path", _files("greta_fap"), ids=lambda p: p.name)
def test_greta_fap_written_back_token_for_token(tmp_path: Path, path: Path) -> None:
    again = tmp_path / "again.fap"
    write_animation(read_animation(path), again)
    original = [line.split() for line in path.read_text().splitlines()[1:]]
    written = [line.split() for line in again.read_text().splitlines()[1:]]
    assert written == original
    assert greta_frames(again) == greta_frames(path)


def _greta_state(path: Path) -> dict[int, dict[int, int]]:
    """What Greta's player holds at each frame number of the file (its APFrameList blends each
    frame's masked values into the current one)."""
    state: dict[int, int] = {}
    held = {}
    for number, values in sorted(greta_frames(path), key=lambda frame: frame[0]):
        state.update(values)
        held[number] = dict(state)
    return held


@pytest.mark.parametrize(
    ("name", "frames", "first", "jump"),
    [("Salutation_1.bap", 163, 4, None), ("1-Welcome_4170.bap", 240, 3, (90, 113))],
)
def test_greta_bap_reads_as_greta_plays_it(
    tmp_path: Path, name: str, frames: int, first: int, jump: tuple[int, int] | None
) -> None:
    path = REAL / "greta_bap" / name
    assert path.read_text().split("\n", 1)[0].endswith(" 25 1")  # the stale header
    numbers = [number for number, _ in greta_frames(path)]
    assert (len(numbers), numbers[0]) == (frames, first)
    if jump:
        assert numbers[numbers.index(jump[0]) + 1] == jump[1]
    animation = read_animation(path)
    assert animation.fps == 25.0
    assert animation.n_frames == numbers[-1] + 1
    held = _greta_state(path)
    for number in numbers:
        for channel in animation.names:
            bap, sign = BAP_CHANNELS[channel]
            expected = sign * held[number].get(bap, 0) * ANGLE_UNIT
            assert animation.column(channel)[number] == pytest.approx(expected, abs=1e-12)
    # written back, Greta plays the joints laughlab knows the same, frame by frame
    again = tmp_path / "again.bap"
    write_animation(animation, again)
    replay = dict(greta_frames(again))
    for number in numbers:
        for channel in animation.names:
            bap = BAP_CHANNELS[channel][0]
            assert replay[number][bap] == held[number].get(bap, 0)


# --- BVH ------------------------------------------------------------------------------------


def test_gretas_bvh_through_blenders_reading() -> None:
    imported = blender_bvh(REAL / "bvh" / "c-Walkaround.bvh")
    assert imported.frame_count == imported.motion.shape[0] == 534
    assert imported.frame_time == 0.016667
    assert next(iter(imported.nodes)) == "Hips"
    assert [axis for axis, _ in imported.nodes["Hips"].rotation_channels] == ["Z", "X", "Y"]
    fps, base = imported.scene_fps  # six digits leave Blender a scene rate of 59.9988
    assert fps == 60
    assert base == pytest.approx(1.00002, abs=1e-6)


# --- Live Link Face ----------------------------------------------------------------------------

RECORDING = REAL / "livelink" / "MySlate_3_Jason_Millers_iPhone.csv"


def test_live_link_recording_reads_at_60_fps_on_its_timecodes() -> None:
    with RECORDING.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0][:2] == ["Timecode", "BlendShapeCount"]
    assert rows[0][2:] == list(COLUMNS)
    animation = read_animation(RECORDING)
    assert animation.fps == 60.0
    # 328 rows from 00:32:09:07.867 to 00:32:14:35.066: 327.2 frames of timecode
    assert animation.n_frames == 328
    assert {"open_jaw", "raise_l_cornerlip", "pitch_l_eyeball", "head_yaw"} <= set(animation.names)
    jaw = animation.column("open_jaw")
    assert jaw.max() == pytest.approx(
        700 * max(float(r[2 + COLUMNS.index("JawOpen")]) for r in rows[1:]), rel=0.01
    )


def test_live_link_timecodes_token_for_token() -> None:
    with RECORDING.open() as handle:
        codes = [row[0] for row in csv.reader(handle)][1:]
    assert codes[217:219] == ["00:32:12:44.999", "00:32:12:46.000"]  # the phone's clock skips
    for code in codes:
        hours, minutes, seconds, rest = code.split(":")
        frame, thousandths = rest.split(".")
        position = ((int(hours) * 60 + int(minutes)) * 60 + int(seconds)) * 60 + int(frame)
        assert timecode(position + int(thousandths) / 1000, 60) == code
    # laughlab's rows from the recording's first frame: every frame once, as the phone counts
    written = [timecode(115747 + i, 60) for i in range(217)]
    assert [c.split(".")[0] for c in written] == [c.split(".")[0] for c in codes[:217]]
