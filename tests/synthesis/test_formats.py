"""Animation files: round trips of laughlab's own formats, exports parsed independently."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from synthesis import Animation, SynthesisError
from synthesis.faps import (
    BODY_JOINTS,
    EYEBROW_CHANNELS,
    HEAD_CHANNELS,
    LIP_JAW_CHANNELS,
    body_channels,
    channel_unit,
)
from synthesis.formats import EXPORT_SUFFIXES, read_animation, write_animation
from synthesis.formats.arkit import COLUMNS
from synthesis.formats.bvh import depth_first


@pytest.fixture
def animation(rng: np.random.Generator) -> Animation:
    names = (*LIP_JAW_CHANNELS, *EYEBROW_CHANNELS, *HEAD_CHANNELS, "lift_l_cheek", *body_channels())
    values = rng.normal(0.0, 100.0, size=(40, len(names)))
    rotations = [i for i, n in enumerate(names) if channel_unit(n) == "rad"]
    values[:, rotations] = rng.normal(0.0, 0.1, size=(40, len(rotations)))
    return Animation.from_names(25.0, names, [channel_unit(n) for n in names], values)


@pytest.mark.parametrize("suffix", [".json", ".npz"])
def test_native_formats_round_trip(tmp_path: Path, animation: Animation, suffix: str) -> None:
    path = tmp_path / f"a{suffix}"
    write_animation(animation, path)
    back = read_animation(path)
    assert back.fps == animation.fps
    assert back.channels == animation.channels
    np.testing.assert_allclose(back.values, animation.values, atol=1e-3)


def test_fap_round_trip_in_fapu_and_angle_units(tmp_path: Path, animation: Animation) -> None:
    path = tmp_path / "a.fap"
    write_animation(animation, path)
    lines = path.read_text().splitlines()
    assert lines[0] == f"2.1 laughlab 25 {animation.n_frames}"
    assert len(lines[1].split()) == 69
    assert len(lines) == 1 + 2 * animation.n_frames
    back = read_animation(path)
    for name in (*LIP_JAW_CHANNELS, *EYEBROW_CHANNELS, "lift_l_cheek"):
        np.testing.assert_allclose(back.column(name), animation.column(name), atol=0.5)
    for name in HEAD_CHANNELS:  # written in 1e-5 rad
        np.testing.assert_allclose(back.column(name), animation.column(name), atol=1e-5)
    assert not any("." in n for n in back.names)


def test_bap_round_trip_of_the_papers_joints(tmp_path: Path, animation: Animation) -> None:
    path = tmp_path / "a.bap"
    write_animation(animation, path)
    assert len(path.read_text().splitlines()[1].split()) == 295
    back = read_animation(path)
    for name in ("vt3.pitch", "vl2.yaw", "l_acromioclavicular.roll", "r_sternoclavicular.yaw"):
        np.testing.assert_allclose(back.column(name), animation.column(name), atol=1e-5)


def test_bvh_parses_with_an_independent_reader(tmp_path: Path, animation: Animation) -> None:
    import bvhio

    path = tmp_path / "a.bvh"
    write_animation(animation, path)
    container = bvhio.readAsBvh(str(path))
    assert container.FrameCount == animation.n_frames
    assert container.FrameTime == pytest.approx(1 / 25.0)
    names = [joint.Name for joint, _, _ in container.Root.layout()]
    assert names == [j.name for j in depth_first()]
    spine3 = next(j for j, _, _ in container.Root.layout() if j.Name == "Spine3")
    assert len(spine3.Keyframes) == animation.n_frames


def test_head_rotation_adds_to_skullbase_in_bvh(tmp_path: Path) -> None:
    names = ("head_pitch", "skullbase.pitch")
    values = np.array([[0.1, 0.05], [0.2, 0.0]])
    animation = Animation.from_names(10.0, names, ["rad", "rad"], values)
    path = tmp_path / "h.bvh"
    write_animation(animation, path)
    motion = path.read_text().split("Frame Time:")[1].splitlines()[1:]
    columns = np.array([[float(v) for v in line.split()] for line in motion])
    head_x = 6 + 3 * [j.name for j in depth_first()][1:].index("Head") + 1
    np.testing.assert_allclose(columns[:, head_x], np.degrees([0.15, 0.2]), atol=1e-4)
    assert len(BODY_JOINTS) == 12


def test_arkit_csv_has_live_link_face_columns(tmp_path: Path, animation: Animation) -> None:
    path = tmp_path / "a.csv"
    write_animation(animation, path)
    with path.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0][:2] == ["Timecode", "BlendShapeCount"]
    assert rows[0][2:] == list(COLUMNS)
    assert len(rows) == animation.n_frames + 1
    values = np.array([[float(v) for v in row[2:]] for row in rows[1:]])
    shapes = values[:, :52]
    assert shapes.min() >= 0.0
    assert shapes.max() <= 1.0
    jaw = values[:, COLUMNS.index("JawOpen")]
    expected = np.clip(animation.column("open_jaw") / 700.0, 0, 1)
    np.testing.assert_allclose(jaw, expected, atol=1e-6)
    assert [row[0] for row in rows[1:4]] == [
        "00:00:00:00.000",
        "00:00:00:01.000",
        "00:00:00:02.000",
    ]
    assert [row[0] for row in rows[25:28]] == [
        "00:00:00:24.000",
        "00:00:01:00.000",
        "00:00:01:01.000",
    ]


def test_unknown_suffix_and_bad_files_are_clear_errors(
    tmp_path: Path, animation: Animation
) -> None:
    with pytest.raises(SynthesisError, match=r"unknown animation format '\.xyz'"):
        write_animation(animation, tmp_path / "a.xyz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04 truncated")
    with pytest.raises(SynthesisError, match=r"bad\.npz"):
        read_animation(bad)
    fap = tmp_path / "bad.fap"
    fap.write_text("2.1 x 25 3\n0 1\n0 5\n0 1\n")
    with pytest.raises(SynthesisError, match="line 4: a mask line without its value line"):
        read_animation(fap)
    assert set(EXPORT_SUFFIXES) == {".json", ".npz", ".fap", ".bap", ".bvh", ".csv"}
