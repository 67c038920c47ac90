"""Other tools' conventions, reproduced in fixtures written here (after the real files in
``../shared/real-formats``, which ``test_real_formats.py`` reads when present): Greta's FAP and
BAP numbering and playback, Blender's BVH import, Live Link Face timecodes, and the TextGrid,
HTK and Greta-folder forms found in the wild."""

from __future__ import annotations

import csv
import warnings
from pathlib import Path

import numpy as np
import pytest
from other_readers import blender_bvh, greta_frames

from synthesis import Animation, SynthesisError, SynthesisWarning, read_request
from synthesis.faps import body_channels, channel_unit
from synthesis.formats import read_animation, write_animation
from synthesis.formats.arkit import COLUMNS, timecode
from synthesis.formats.bvh import JOINTS
from synthesis.io import greta


def _animation(fps: float, names: list[str], values: np.ndarray) -> Animation:
    return Animation.from_names(fps, names, [channel_unit(n) for n in names], values)


def _mask(tokens: int, numbers: set[int]) -> str:
    """A Greta mask line with a trailing space, as Greta writes it."""
    return "".join("1 " if k in numbers else "0 " for k in range(1, tokens + 1))


# --- Greta .fap: mask token k (from 1) is FAP k ---------------------------------------------

# In the style of Greta's bin/faps/AU Interpolation_*.fap: a name with a space, one frame, the
# four eyelid FAPs 19-22 set.
GRETA_STYLE_FAP = f"2.1 AU Squint_7.fap 25 1\n{_mask(69, {19, 20, 21, 22})}\n0 512 512 240 240 \n"


@pytest.mark.parametrize("tokens", [69, 68])
def test_greta_fap_token_k_is_fap_k(tmp_path: Path, tokens: int) -> None:
    path = tmp_path / "squint.fap"
    path.write_text(
        GRETA_STYLE_FAP.replace(_mask(69, {19, 20, 21, 22}), _mask(tokens, {19, 20, 21, 22}))
    )
    animation = read_animation(path)
    assert animation.names == (
        "close_t_l_eyelid",
        "close_t_r_eyelid",
        "close_b_l_eyelid",
        "close_b_r_eyelid",
    )
    np.testing.assert_array_equal(animation.values, [[512, 512, 240, 240]])


def test_greta_fap_written_back_token_for_token(tmp_path: Path) -> None:
    source = tmp_path / "squint.fap"
    source.write_text(GRETA_STYLE_FAP)
    again = tmp_path / "again.fap"
    write_animation(read_animation(source), again)
    original, written = source.read_text().splitlines(), again.read_text().splitlines()
    assert [line.split() for line in written[1:]] == [line.split() for line in original[1:]]


def test_greta_reads_laughlab_faps_as_the_same_faps(tmp_path: Path) -> None:
    names = ["open_jaw", "close_t_l_eyelid", "raise_l_cornerlip_o", "head_pitch", "head_roll"]
    values = np.array([[300.0, 100.0, 50.0, 0.1, -0.02], [310.0, 0.0, 60.0, 0.12, 0.0]])
    path = tmp_path / "laugh.fap"
    write_animation(_animation(25.0, names, values), path)
    assert len(path.read_text().splitlines()[1].split()) == 69
    frames = greta_frames(path)
    assert [number for number, _ in frames] == [0, 1]
    assert frames[0][1] == {3: 300, 19: 100, 59: 50, 48: 10000, 50: -2000}
    assert frames[1][1] == {3: 310, 19: 0, 59: 60, 48: 12000, 50: 0}


def test_fap_and_bap_are_written_at_gretas_25_fps(tmp_path: Path) -> None:
    times = np.arange(60) / 60.0
    animation = _animation(60.0, ["open_jaw", "vt3.pitch"], np.column_stack([1000 * times, times]))
    for suffix in (".fap", ".bap"):
        path = tmp_path / f"a{suffix}"
        write_animation(animation, path)
        assert path.read_text().split("\n", 1)[0] == "2.1 laughlab 25 25"
        back = read_animation(path)
        assert back.fps == 25.0
        name = "open_jaw" if suffix == ".fap" else "vt3.pitch"
        scale = 1000 if suffix == ".fap" else 1
        np.testing.assert_allclose(back.column(name), scale * np.arange(25) / 25, atol=1e-3)


# --- Greta .bap: stale header, frame numbers with gaps, masks that change ----------------

# In the style of Greta's bin/Salutation_1.bap: the header still says "25 1", frames are
# numbered from where the animation started (3), one frame masks nothing, the mask changes,
# and frame numbers jump (5 -> 9). BAP 33 is r_shoulder_flexion, 89 vt6_tilt, 60 vc4_roll.
GRETA_STYLE_BAP = (
    "2.1 Wave_2 25 1\n"
    f"{_mask(295, set())}\n3 \n"
    f"{_mask(295, {33, 89})}\n4 -20000 1500 \n"
    f"{_mask(295, {33})}\n5 -30000 \n"
    f"{_mask(295, {60, 89})}\n9 700 2500 \n"
)


def test_greta_bap_plays_frames_at_their_numbers_holding_unmasked_values(tmp_path: Path) -> None:
    path = tmp_path / "wave.bap"
    path.write_text(GRETA_STYLE_BAP)
    animation = read_animation(path)
    assert animation.fps == 25.0
    assert animation.n_frames == 10
    assert set(animation.names) == {"r_shoulder.pitch", "vt6.pitch", "vc4.roll"}
    np.testing.assert_allclose(
        animation.column("vt6.pitch"), [0, 0, 0, 0, 0.015, 0.015, 0.015, 0.015, 0.015, 0.025]
    )
    np.testing.assert_allclose(animation.column("r_shoulder.pitch"), [0] * 4 + [-0.2] + [-0.3] * 5)
    np.testing.assert_allclose(animation.column("vc4.roll"), [0] * 9 + [0.007])


def test_bap_carries_neck_and_arm_joints_with_gretas_numbers(tmp_path: Path) -> None:
    names = list(body_channels())
    values = np.tile(np.linspace(0.01, 0.36, len(names)), (3, 1))
    path = tmp_path / "body.bap"
    write_animation(_animation(25.0, names, values), path)
    frames = greta_frames(path)
    assert len(frames) == 3
    first = frames[0][1]
    value = dict(zip(names, np.round(values[0] / 1e-5).astype(int), strict=True))
    assert first[60] == value["vc4.roll"]  # vc4_roll, torsion, tilt
    assert first[61] == value["vc4.yaw"]
    assert first[62] == value["vc4.pitch"]
    assert first[32] == value["l_shoulder.pitch"]  # l_shoulder_flexion
    assert first[35] == -value["r_shoulder.roll"]  # r_shoulder_abduct: outward is negative
    back = read_animation(path)
    for name in ("vc4.pitch", "l_shoulder.yaw", "r_shoulder.roll", "vl2.roll"):
        np.testing.assert_allclose(back.column(name), values[:, names.index(name)], atol=1e-5)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("2.1 x 25 1\n0 1 2\n0 5\n", "line 2: expected a mask of at most 69 0/1 tokens"),
        ("2.1 x 25 1\n0 1\n0 5 6\n", "line 3: frame 0 has 2 finite values for the 1 parameters"),
        ("2.1 x 25 1\n0 1\n-3 5\n", "line 3: frame number -3 is outside 0..15000"),
        ("2.1 x 25 1\n0 1\nzero 5\n", "line 3: expected '<frame> <values>' as numbers"),
        ("2.1 x 0 1\n0 1\n0 5\n", "header frame rate '0' must be in 1..1000"),
        ("0 1\n", "missing header"),
    ],
)
def test_bad_fap_files_say_where(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.fap"
    path.write_text(text)
    with pytest.raises(SynthesisError, match=message.replace("(", r"\(").replace(")", r"\)")):
        read_animation(path)


# --- BVH as Blender's importer takes it -----------------------------------------------------


def _agent_rotation(animation: Animation, joint: str, frame: int) -> np.ndarray:
    """The agent's own local rotation of a BVH joint (app.agent.skeleton's composition)."""
    from app.agent.skeleton import joint_rotation
    from synthesis.formats.bvh import BvhJoint

    bvh_joint: BvhJoint = next(j for j in JOINTS if j.name == joint)
    matrix = np.eye(3)
    for source in bvh_joint.sources:
        prefix = "head_" if source == "head" else f"{source}."
        pitch, yaw, roll = (
            animation.column(prefix + axis)[frame] if prefix + axis in animation.names else 0.0
            for axis in ("pitch", "yaw", "roll")
        )
        name = "skullbase" if source == "head" else source
        matrix = matrix @ joint_rotation(name, pitch, yaw, roll)
    return matrix


@pytest.mark.parametrize("fps", [25.0, 30.0, 60.0])
def test_bvh_imports_in_blenders_conventions(
    tmp_path: Path, rng: np.random.Generator, fps: float
) -> None:
    names = [*body_channels(), "head_pitch", "head_yaw", "head_roll"]
    values = rng.normal(0.0, 0.25, size=(12, len(names)))
    animation = _animation(fps, names, values)
    path = tmp_path / "laugh.bvh"
    write_animation(animation, path)
    imported = blender_bvh(path)
    assert imported.scene_fps == (int(fps), 1.0)
    assert imported.frame_count == imported.motion.shape[0] == 12
    assert list(imported.nodes) == [j.name for j in _depth_first_names()]
    for joint in ("Spine", "Head", "LeftCollar", "RightShoulder", "LeftArm", "Neck"):
        for frame in (0, 7):
            np.testing.assert_allclose(
                imported.rotation(joint, frame), _agent_rotation(animation, joint, frame), atol=1e-6
            )


def _depth_first_names() -> list:
    from synthesis.formats.bvh import depth_first

    return depth_first()


# --- Live Link Face CSV ---------------------------------------------------------------------


@pytest.mark.parametrize("fps", [25, 30, 60])
def test_live_link_timecodes_count_every_frame_once(fps: int) -> None:
    codes = [timecode(i, fps) for i in range(3 * fps + 5)]
    frames = [code.split(":")[3] for code in codes]
    assert frames[: fps + 2] == [f"{i:02d}.000" for i in range(fps)] + ["00.000", "01.000"]
    assert len(set(codes)) == len(codes)
    assert codes[fps] == "00:00:01:00.000"
    assert timecode(3600 * fps + 61 * fps + 3, fps) == "01:01:01:03.000"
    assert timecode(28, 25) == "00:00:01:03.000"  # not 00:00:01:03.999 on the next row
    assert timecode(29, 25) == "00:00:01:04.000"


STEP = 1.0006
"""Frames of timecode between rows of the capture below (the real one has about 1.0005)."""


def live_link_style_capture(path: Path, *, rows: int = 90, drop: int | None = None) -> list[str]:
    """A capture written as an iPhone's Live Link Face writes it (after a real recording):
    61 columns, 60 fps, and a phone clock a little slow, so ``.mmm`` creeps up by a fraction of
    a thousandth of a frame a row and, once past .999, the frame number skips (the real one goes
    ``12:44.999`` then ``12:46.000``). The jaw opens with the row number; the eyes look down
    and to the face's right.
    """
    header = ["Timecode", "BlendShapeCount", *COLUMNS]
    lines, codes = [",".join(header)], []
    for row in range(rows):
        if row == drop:
            continue
        position = (32 * 60 + 12) * 60 + 44 + 0.990 + row * STEP  # 00:32:12:44.990 onwards
        code = timecode(position, 60)
        values = np.zeros(len(COLUMNS))
        values[COLUMNS.index("JawOpen")] = row / rows
        values[COLUMNS.index("MouthSmileLeft")] = 0.5
        values[COLUMNS.index("LeftEyePitch")] = 0.2
        values[COLUMNS.index("LeftEyeYaw")] = 0.05
        codes.append(code)
        lines.append(",".join([code, "61", *(f"{v:.10f}" for v in values)]))
    path.write_text("\r\n".join(lines) + "\r\n")
    return codes


def test_live_link_capture_reads_at_its_rate_on_its_timecodes(tmp_path: Path) -> None:
    path = tmp_path / "capture.csv"
    codes = live_link_style_capture(path)
    assert codes[:3] == ["00:32:12:44.990", "00:32:12:45.991", "00:32:12:46.991"]
    assert codes[15:18] == ["00:32:12:59.999", "00:32:13:01.000", "00:32:13:02.000"]  # 00 skipped
    animation = read_animation(path)
    assert animation.fps == 60.0
    assert animation.n_frames == int(89 * STEP) + 1
    jaw = animation.column("open_jaw")
    # row r is at r * STEP frames: frame f holds the jaw of row f / STEP
    np.testing.assert_allclose(jaw, 700 * (np.arange(animation.n_frames) / STEP) / 90, atol=0.01)
    np.testing.assert_allclose(animation.column("raise_l_cornerlip"), 110.0)
    np.testing.assert_allclose(animation.column("raise_l_cornerlip_o"), 110.0)
    np.testing.assert_allclose(animation.column("pitch_l_eyeball"), 0.2 / 1e-5)
    np.testing.assert_allclose(animation.column("yaw_l_eyeball"), -0.05 / 1e-5)
    assert "head_pitch" in animation.names


def test_live_link_dropped_and_repeated_frames(tmp_path: Path) -> None:
    path = tmp_path / "dropped.csv"
    live_link_style_capture(path, rows=20, drop=5)
    animation = read_animation(path)
    assert animation.n_frames == int(19 * STEP) + 1
    jaw = animation.column("open_jaw")
    np.testing.assert_allclose(jaw[5], 700 * (5 / STEP) / 20, atol=2e-3)  # interpolated
    lines = path.read_text().splitlines()
    lines.insert(3, lines[2].replace(lines[2].split(",")[2], "0.99"))  # row 2 again
    path.write_text("\n".join(lines) + "\n")
    assert read_animation(path).n_frames == animation.n_frames


def test_laughlab_capture_round_trip(tmp_path: Path) -> None:
    # a smile on the left (inner and outer corner alike), a frown on the right (inner corner:
    # the one MouthFrownRight reads)
    names = ["open_jaw", "raise_l_cornerlip", "raise_l_cornerlip_o", "raise_r_cornerlip",
             "close_t_l_eyelid", "head_yaw", "head_pitch", "pitch_r_eyeball",
             "yaw_l_eyeball"]  # fmt: skip
    frames = 75
    ramp = np.linspace(0.0, 1.0, frames)
    values = np.column_stack(
        [600 * ramp, 150 * ramp, 150 * ramp, -100 * ramp, 900 * ramp[::-1],
         0.2 * ramp, -0.1 * ramp, 8000 * ramp, -3000 * ramp]
    )  # fmt: skip
    path = tmp_path / "laugh.csv"
    write_animation(_animation(30.0, names, values), path)
    back = read_animation(path)
    assert back.fps == 30.0
    assert back.n_frames == frames
    for name in names:
        np.testing.assert_allclose(back.column(name), values[:, names.index(name)], atol=1e-3)


def test_live_link_rate_from_the_second_boundary(tmp_path: Path) -> None:
    path = tmp_path / "thirty.csv"
    header = ",".join(["Timecode", "BlendShapeCount", *COLUMNS])
    rows = [f"{timecode(30 * 7 + 20 + i, 30)},61," + ",".join(["0.1"] * 61) for i in range(20)]
    path.write_text(header + "\n" + "\n".join(rows) + "\n")
    animation = read_animation(path)
    assert animation.fps == 30.0
    assert animation.n_frames == 20


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda lines: ["Time,Count,JawOpen", *lines[1:]], "not a Live Link Face CSV"),
        (lambda lines: ["Timecode,BlendShapeCount,Foo", "00:00:00:00.000,1,0"], "no ARKit"),
        (
            lambda lines: [lines[0], "12:00:00.000,61," + lines[1].split(",", 2)[2]],
            "line 2: timecode",
        ),
        (
            lambda lines: [lines[0], lines[2], lines[1]],
            "line 3: timecode '00:00:00:00.000' is before",
        ),
        (lambda lines: [lines[0], lines[1].replace(",0.000000", ",x", 1)], "line 2: expected 63"),
        (lambda lines: lines[:1], "no frames"),
    ],
)
def test_bad_captures_say_where(tmp_path: Path, edit, message: str) -> None:  # type: ignore[no-untyped-def]
    good = tmp_path / "good.csv"
    write_animation(_animation(25.0, ["open_jaw"], np.zeros((3, 1))), good)
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(edit(good.read_text().splitlines())) + "\n")
    with pytest.raises(SynthesisError, match=message.replace("(", r"\(")) as error:
        read_animation(path)
    assert str(error.value).startswith(str(path))


# --- TextGrids in the forms praatio's test files show --------------------------------------

LAUGH = [(0.0, 0.12, "fricative"), (0.12, 0.28, "a"), (0.28, 0.4, "")]


def _short(
    intervals: list[tuple[float, float, str]], *, name: str = "phones", zero: str = "0"
) -> str:
    end = intervals[-1][1]
    rows = "".join(f'{a}\n{b}\n"{t}"\n' for a, b, t in intervals).replace("\n0\n", f"\n{zero}\n", 1)
    return (
        f'File type = "ooTextFile"\nObject class = "TextGrid"\n\n{zero}\n{end}\n<exists>\n2\n'
        f'"IntervalTier"\n"{name}"\n{zero}\n{end}\n{len(intervals)}\n{rows}'
        f'"TextTier"\n"events"\n0\n{end}\n1\n0.2\n"peak"\n'
    )


def _elan_long(intervals: list[tuple[float, float, str]], *, first_start: float) -> str:
    """Long form as ELAN exports it: ``item[1]:``, ``intervals [k]`` without a colon, and the
    first interval starting after 0 (the time before it unlabelled)."""
    end = intervals[-1][1]
    rows = []
    for k, (start, b, t) in enumerate(intervals, start=1):
        a = first_start if k == 1 else start
        rows.append(f"        intervals [{k}]\n            xmin = {a}\n            xmax = {b}\n"
                    f'            text = "{t}"\n')  # fmt: skip
    return (
        'File type = "ooTextFile"\nObject class = "TextGrid"\n\nxmin = 0.0\n'
        f"xmax = {end}\ntiers? <exists>\nsize = 1\nitem []:\n    item[1]:\n"
        f'        class = "IntervalTier"\n        name = "phone"\n        xmin = 0.0\n'
        f"        xmax = {end}\n        intervals: size = {len(intervals)}\n" + "".join(rows)
    )


@pytest.mark.parametrize(
    ("encoding", "newline", "zero"),
    [
        ("utf-8", "\n", "0"),
        ("utf-8", "\r\n", "0"),
        ("utf-8", "\r\n", "-0"),
        ("utf-16-be", "\n", "-0"),
    ],
)
def test_laugh_textgrids_in_every_form_load(
    tmp_path: Path, encoding: str, newline: str, zero: str
) -> None:
    path = tmp_path / "laugh.TextGrid"
    text = _short(LAUGH, zero=zero).replace("\n", newline)
    data = text.encode(encoding)
    path.write_bytes(b"\xfe\xff" + data if encoding == "utf-16-be" else data)
    request = read_request(path)
    assert request.labels == ("fricative", "a", "silence")
    assert request.duration == pytest.approx(0.4)


def test_elan_style_textgrid_leaves_silence_unlabelled(tmp_path: Path) -> None:
    path = tmp_path / "elan.TextGrid"
    path.write_text(_elan_long([*LAUGH[:2], (0.3, 0.4, "e")], first_start=0.0125))
    request = read_request(path)
    assert request.labels == ("silence", "fricative", "a", "silence", "e")
    np.testing.assert_allclose(
        [p.duration for p in request.phonemes], [0.0125, 0.1075, 0.16, 0.02, 0.1]
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (_short([(0, 0.2, '""BOBBY""\nNoun'), (0.2, 0.4, "a")], name="words"),
         "tier 1 ('words'): intervals [1] (0.0000-0.2000 s): "
         "unknown pseudo-phoneme label ('\"BOBBY\"\\nNoun')"),
        (_short([(0, 0.2, "a"), (0.2, 0.3, "m")]),
         "tier 1 ('phones'): intervals [2] (0.2000-0.3000 s)"),
        (_elan_long([(0, 0.2, "a"), (0.2, 0.3, "AA1")], first_start=0.0125),
         "tier 1 ('phone'): intervals [2] (0.2000-0.3000 s): unknown pseudo-phoneme label ('AA1')"),
        (_short([(0, 0.2, "a"), (0.1, 0.3, "e")]),
         "tier 1 ('phones'): intervals [2] ('e') starts at 0.1000 s, overlapping"),
        (_short([(0, 0.2, "a"), (0.2, 0.2, "e")]),
         "tier 1 ('phones'): intervals [2] (0.2000-0.2000 s): duration=0.0"),
    ],
)  # fmt: skip
def test_speech_and_broken_textgrids_name_tier_and_praats_interval(
    tmp_path: Path, text: str, message: str
) -> None:
    path = tmp_path / "speech.TextGrid"
    path.write_text(text)
    with pytest.raises(SynthesisError) as error:
        read_request(path)
    assert message in str(error.value)
    assert "\n" not in str(error.value).replace("\\n", "")


# --- HTK labels in the forms found in the wild ----------------------------------------------


def test_htk_right_aligned_columns_and_seconds(tmp_path: Path) -> None:
    aligned = tmp_path / "aligned.lab"
    aligned.write_text("         0    1200000 fricative\n   1200000    2800000 a\n")
    seconds = tmp_path / "seconds.lab"
    seconds.write_text("0 0.12 fricative\n0.12 0.28 a\n")
    for path in (aligned, seconds):
        request = read_request(path)
        assert request.labels == ("fricative", "a")
        assert request.duration == pytest.approx(0.28)


def test_htk_full_context_labels_are_refused_in_one_short_line(tmp_path: Path) -> None:
    path = tmp_path / "speech.lab"
    label = "x^x-sil+sil=ao@x_x/A:0_0_0/B:x-x-x@x-x&x-x#x-x$x-x!x-x;x-x|x/C:0+0+0/D:0_0/E:x+x@x"
    path.write_text(f"0 2050000 {label}\n2050000 3400000 {label}\n")
    with pytest.raises(SynthesisError) as error:
        read_request(path)
    message = str(error.value)
    shown = repr(label[:37] + "...")
    assert f"line 1 (0.0000-0.2050 s): unknown pseudo-phoneme label ({shown})" in message
    assert len(message) < 300


# --- Greta laugh folders as Greta's data holds them -----------------------------------------


def test_greta_folder_drops_zero_frame_phonemes_with_a_warning(tmp_path: Path) -> None:
    folder = tmp_path / "laugh"
    folder.mkdir()
    # one value per line with Windows line ends, as in Greta's data; a 0-frame phoneme first
    (folder / greta.PHONEMES_FILE).write_text("1\r\n12\r\n6\r\n1\r\n", newline="")
    (folder / greta.DURATIONS_FILE).write_text("0\r\n5\r\n0\r\n3\r\n", newline="")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        request = read_request(folder)
    assert request.labels == ("a", "silence")
    assert request.duration == pytest.approx(8 / 25)
    assert any(
        issubclass(w.category, SynthesisWarning)
        and "dropped 2 phoneme(s) of 0 frames" in str(w.message)
        for w in caught
    )


def test_capture_csv_reads_back_what_the_writer_wrote_row_for_row(tmp_path: Path) -> None:
    path = tmp_path / "a.csv"
    write_animation(_animation(60.0, ["open_jaw"], np.linspace(0, 700, 130)[:, None]), path)
    with path.open() as handle:
        codes = [row[0] for row in csv.reader(handle)][1:]
    assert codes[59:62] == ["00:00:00:59.000", "00:00:01:00.000", "00:00:01:01.000"]
    np.testing.assert_allclose(
        read_animation(path).column("open_jaw"), np.linspace(0, 700, 130), atol=1e-3
    )
