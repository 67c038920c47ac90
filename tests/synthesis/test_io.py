"""Laugh request files: round-trips, Praat interoperability, prosody fitting, and bad input."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import parselmouth
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from parselmouth.praat import call
from scipy.io import wavfile

from synthesis import (
    PHONEMES,
    LaughRequest,
    Phoneme,
    Prosody,
    SynthesisError,
    SynthesisWarning,
    read_request,
    write_request,
)
from synthesis.io import greta

FIXTURES = Path(__file__).parents[1] / "fixtures" / "requests"

FUZZ = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def _request(rng: np.random.Generator, *, n: int = 12) -> LaughRequest:
    """Random labels; durations of whole 25 fps frames, so that every format is exact."""
    labels = rng.choice(PHONEMES, size=n)
    frames = rng.integers(1, 10, size=n)
    phonemes = tuple(
        Phoneme(str(label), int(f) / 25) for label, f in zip(labels, frames, strict=True)
    )
    n_frames = round(sum(p.duration for p in phonemes) * 100)
    pitch = np.where(rng.random(n_frames) < 0.6, rng.uniform(100, 900, n_frames), 0.0)
    prosody = Prosody(100, pitch, rng.uniform(1e-3, 5e-2, n_frames))
    return LaughRequest(phonemes, prosody=prosody, intensity=float(rng.uniform(0, 1)))


def _durations(request: LaughRequest) -> np.ndarray:
    return np.array([p.duration for p in request.phonemes])


# name, holds prosody and intensity, duration precision (s)
ROUND_TRIPS = [
    ("laugh.json", True, 0.0),
    ("laugh.lab", False, 1e-7),
    ("laugh.TextGrid", False, 1e-9),
    ("short.textgrid", False, 1e-9),
    ("greta", True, 1e-9),
]


@pytest.mark.parametrize(("name", "full", "precision"), ROUND_TRIPS)
def test_round_trip(
    tmp_path: Path, rng: np.random.Generator, name: str, full: bool, precision: float
) -> None:
    request = _request(rng)
    path = tmp_path / name
    write_request(request, path, textgrid_format="short" if name.startswith("short") else "long")
    back = read_request(path)
    assert back.labels == request.labels
    np.testing.assert_allclose(_durations(back), _durations(request), rtol=0, atol=precision)
    if full:
        assert back.prosody is not None
        assert request.prosody is not None
        np.testing.assert_array_equal(back.prosody.pitch, request.prosody.pitch)
        np.testing.assert_array_equal(back.prosody.energy, request.prosody.energy)
    else:
        assert back.prosody is None
    if name.endswith(".json"):
        assert back.intensity == request.intensity


def test_textgrid_forms(tmp_path: Path, rng: np.random.Generator) -> None:
    request = _request(rng)
    write_request(request, tmp_path / "long.TextGrid")
    write_request(request, tmp_path / "short.TextGrid", textgrid_format="short")
    assert "intervals [1]:" in (tmp_path / "long.TextGrid").read_text()
    assert "xmin =" not in (tmp_path / "short.TextGrid").read_text()


def test_greta_quantises_to_frames(tmp_path: Path) -> None:
    phonemes = (Phoneme("a", 0.05), Phoneme("e", 0.01), Phoneme("o", 0.13), Phoneme("ic", 0.001))
    prosody = Prosody(100, np.full(19, 200.0), np.full(19, 0.01))
    write_request(LaughRequest(phonemes, prosody=prosody), tmp_path / "g")
    assert (tmp_path / "g" / "durSeq0.txt").read_text().split() == ["1", "1", "3", "1"]
    assert (tmp_path / "g" / "phoSeqIndex0.txt").read_text().split() == ["12", "8", "9", "7"]
    back = read_request(tmp_path / "g")  # prosody was fitted to the quantised total: no warning
    assert back.duration == pytest.approx(0.24)
    assert back.prosody is not None
    assert back.prosody.n_frames == 24


def test_htk_keeps_very_short_phonemes(tmp_path: Path) -> None:
    request = LaughRequest((Phoneme("a", 0.1), Phoneme("click", 1e-9), Phoneme("a", 0.1)))
    write_request(request, tmp_path / "x.lab")
    assert read_request(tmp_path / "x.lab").labels == ("a", "click", "a")


@pytest.mark.parametrize("name", ["laugh.json", "laugh.lab", "laugh.TextGrid", "greta"])
def test_fixtures_agree(name: str) -> None:
    expected = ("fricative", "a", "silence", "a", "ne")
    request = read_request(FIXTURES / name)
    assert request.labels == expected
    np.testing.assert_allclose(_durations(request), [0.12, 0.16, 0.08, 0.16, 0.24], atol=1e-9)
    assert read_request(FIXTURES / "laugh_short.TextGrid").labels == expected


@pytest.mark.parametrize("command", ["Save as text file", "Save as short text file"])
def test_reads_what_praat_writes(tmp_path: Path, command: str) -> None:
    grid = call("Create TextGrid", 0.0, 1.0, "words phones airflow", "airflow")
    call(grid, "Insert boundary", 2, 0.4)
    call(grid, "Set interval text", 2, 1, "a")
    call(grid, "Set interval text", 2, 2, "sil")
    call(grid, "Set interval text", 1, 1, "ha ha é")  # non-ASCII: Praat writes UTF-16
    call(grid, "Insert point", 3, 0.5, "e")
    path = tmp_path / "praat.TextGrid"
    call(grid, command, str(path))
    request = read_request(path)
    assert request.labels == ("a", "silence")
    np.testing.assert_allclose(_durations(request), [0.4, 0.6])


def test_praat_reads_what_laughlab_writes(tmp_path: Path, rng: np.random.Generator) -> None:
    request = _request(rng)
    for form in ("long", "short"):
        path = tmp_path / f"{form}.TextGrid"
        write_request(request, path, textgrid_format=form)
        grid = parselmouth.read(str(path))
        assert call(grid, "Get number of intervals", 1) == len(request.phonemes)
        assert call(grid, "Get label of interval", 1, 3) == request.labels[2]


def test_first_interval_tier_without_a_phone_tier(tmp_path: Path) -> None:
    grid = call("Create TextGrid", 0.0, 1.0, "marks laughter", "marks")
    call(grid, "Set interval text", 2, 1, "o")
    call(grid, "Save as text file", str(tmp_path / "t.TextGrid"))
    assert read_request(tmp_path / "t.TextGrid").labels == ("o",)


def _wav(path: Path, seconds: float) -> Path:
    rate = 16000
    t = np.arange(round(seconds * rate)) / rate
    wavfile.write(path, rate, np.round(8000 * np.sin(2 * np.pi * 250 * t)).astype(np.int16))
    return path


def test_prosody_from_a_recording(tmp_path: Path) -> None:
    wav = _wav(tmp_path / "rec.wav", 0.76)
    request = read_request(FIXTURES / "laugh.TextGrid", wav=wav, intensity=0.3)
    assert request.prosody is not None
    assert request.prosody.n_frames == 76
    assert np.median(request.prosody.pitch) == pytest.approx(250, rel=0.02)
    assert request.intensity == 0.3
    # --wav replaces the request's own prosody.
    greta_request = read_request(FIXTURES / "greta", wav=wav)
    assert greta_request.prosody is not None
    assert np.median(greta_request.prosody.pitch) == pytest.approx(250, rel=0.02)


def test_short_recording_is_padded_with_a_warning(tmp_path: Path) -> None:
    wav = _wav(tmp_path / "rec.wav", 0.5)
    with pytest.warns(SynthesisWarning, match=r"laugh\.lab: prosody padded by 0\.260 s"):
        request = read_request(FIXTURES / "laugh.lab", wav=wav)
    assert request.prosody is not None
    assert request.prosody.n_frames == 76


def test_recording_far_too_short_is_an_error(tmp_path: Path) -> None:
    wav = _wav(tmp_path / "rec.wav", 0.2)
    with pytest.raises(SynthesisError, match=r"laugh\.lab: .*exceeds 0\.5 s.*rec\.wav") as error:
        read_request(FIXTURES / "laugh.lab", wav=wav)
    assert str(error.value).startswith(str(FIXTURES / "laugh.lab"))


def test_missing_recording_names_the_recording(tmp_path: Path) -> None:
    with pytest.raises(SynthesisError, match=r"^\S*nothing\.wav: no such audio file"):
        read_request(FIXTURES / "laugh.lab", wav=tmp_path / "nothing.wav")


def test_intensity_override_is_checked() -> None:
    with pytest.raises(SynthesisError, match=r"intensity=1\.5 must be in \[0, 1\]"):
        read_request(FIXTURES / "laugh.json", intensity=1.5)


def _phonemes_json(*entries: object, **extra: object) -> str:
    return json.dumps({"phonemes": list(entries), **extra})


A = {"label": "a", "duration": 0.2}
GOOD_LAB = "0 1000000 a\n"
GOOD_TEXTGRID = (FIXTURES / "laugh.TextGrid").read_text()
GOOD_SHORT = (FIXTURES / "laugh_short.TextGrid").read_text()

BAD_FILES: list[tuple[str, str | bytes, str]] = [
    ("laugh.json", _phonemes_json({"label": "zz", "duration": 0.1}), "unknown pseudo-phoneme"),
    ("laugh.json", _phonemes_json({"label": "a", "duration": 0}), "duration=0.0 must be > 0"),
    ("laugh.json", _phonemes_json({"label": "a", "duration": -1}), "duration=-1.0 must be > 0"),
    ("laugh.json", _phonemes_json({"label": "a", "duration": 601}), "longer than 600 s"),
    ("laugh.json", _phonemes_json(), "at least one phoneme (got 0)"),
    ("laugh.json", _phonemes_json({"label": "a", "duration": "1"}), "must be a number"),
    ("laugh.json", _phonemes_json({"label": 3, "duration": 1}), "label must be a string"),
    ("laugh.json", _phonemes_json({"label": "a"}), 'missing "duration"'),
    ("laugh.json", _phonemes_json(A, intensity=True), "intensity must be a number"),
    ("laugh.json", _phonemes_json(A, intensity=2), "intensity=2.0 must be in [0, 1]"),
    ("laugh.json", _phonemes_json(A, intesity=0.5), "unknown key ('intesity')"),
    ("laugh.json", json.dumps({"phonemes": "a"}), '"phonemes" must be a list'),
    ("laugh.json", json.dumps([A]), "must be a JSON object, got a list"),
    ("laugh.json", json.dumps({"intensity": 1}), 'missing key "phonemes"'),
    ("laugh.json", '{"phonemes": [{"label": "a", ', "not valid JSON"),
    ("laugh.json", "[" * 100_000, "not valid JSON"),
    ("laugh.json", '{"phonemes": [{"label": "a", "duration": ' + "9" * 5000 + "}]}", "JSON"),
    ("laugh.json", "", "the file is empty"),
    ("laugh.json", " \n\t", "the file is empty"),
    ("laugh.json", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "not a text file"),
    ("laugh.json", b'{"phonemes": []}\x00', "NUL character"),
    (
        "laugh.json",
        _phonemes_json(A, prosody={"rate": 100, "pitch": [float("nan")] * 20, "energy": [0] * 20}),
        "pitch must be finite",
    ),
    (
        "laugh.json",
        _phonemes_json(A, prosody={"rate": 100, "pitch": [1e999], "energy": [0]}),
        "finite",
    ),
    (
        "laugh.json",
        _phonemes_json(A, prosody={"rate": 100, "pitch": [100] * 90, "energy": [0.01] * 90}),
        "exceeds 0.5 s",
    ),
    (
        "laugh.json",
        _phonemes_json(A, prosody={"rate": 100, "pitch": [100] * 20, "energy": [0.01] * 19}),
        "same length",
    ),
    (
        "laugh.json",
        _phonemes_json(A, prosody={"rate": 100, "pitch": [-1.0] * 20, "energy": [0.01] * 20}),
        "pitch must be >= 0",
    ),
    ("laugh.json", _phonemes_json(A, prosody={"rate": 1e300, "pitch": [], "energy": []}), "rate"),
    ("laugh.json", _phonemes_json(A, prosody={"rate": 100, "pitch": [1]}), 'missing "energy"'),
    (
        "laugh.lab",
        "0 1000000 a\n\n1000000 2000000 zz\n",
        "line 3 (0.1000-0.2000 s): unknown pseudo-phoneme label ('zz')",
    ),
    ("laugh.lab", "0 1 a\n1 3 e\n", "0.3 µs in HTK's 100 ns units"),
    ("laugh.lab", "0 0.1 a\n0.1 0.3 zz\n", "line 2 (0.1000-0.3000 s): unknown"),
    ("laugh.lab", "0 0 a\n", "must be > 0"),
    ("laugh.lab", "0 2000000 a\n1000000 3000000 e\n", "overlapping"),
    ("laugh.lab", "0 1000000 a\n2000000 3000000 e\n", "gap before line 2 ('e')"),
    ("laugh.lab", "1000000 2000000 a\n", "gap before line 1 ('a'): starts at 0.1000 s, not at 0"),
    ("laugh.lab", "-1000000 2000000 a\n", "before t = 0"),
    ("laugh.lab", "0 abc a\n", "end time is not a number ('abc')"),
    ("laugh.lab", "0 nan a\n", "not finite ('nan')"),
    ("laugh.lab", "0 7000000000 a\n", "longer than 600 s"),
    ("laugh.lab", "0 1000000 a\n1000000 2", "line 2: expected 'start end label'"),
    ("laugh.lab", "///\n", "multi-level"),
    ("laugh.lab", "\n\n", "the file is empty"),
    ("laugh.lab", b"\xff\xfe\x00\xd8", "not a text file"),
    ("laugh.TextGrid", GOOD_TEXTGRID[: len(GOOD_TEXTGRID) // 2], "truncated TextGrid"),
    ("laugh.TextGrid", GOOD_SHORT[: len(GOOD_SHORT) - 30], "truncated TextGrid"),
    (
        "laugh.TextGrid",
        GOOD_TEXTGRID.replace('"ne"', '"zz"'),
        "tier 1 ('phonemes'): intervals [5] (0.52",
    ),
    ("laugh.TextGrid", GOOD_TEXTGRID.replace("xmin = 0.52", "xmin = 0.5"), "overlapping"),
    ("laugh.TextGrid", GOOD_TEXTGRID.replace("xmax = 0.12", "xmax = nan"), "not finite ('nan')"),
    ("laugh.TextGrid", GOOD_TEXTGRID.replace("IntervalTier", "TextTier"), "a quoted string"),
    ("laugh.TextGrid", GOOD_TEXTGRID + '\n"extra"\n', "unexpected content"),
    ("laugh.TextGrid", GOOD_TEXTGRID.replace('"TextGrid"', '"Pitch 1"'), "not a TextGrid"),
    ("laugh.TextGrid", "hello world\n", 'no "ooTextFile" header'),
    ("laugh.TextGrid", b"ooBinaryFile\x08TextGrid\x00\x00\x00\x00", "not a text file"),
    (
        "laugh.TextGrid",
        'File type = "ooTextFile"\nObject class = "TextGrid"\n0\n1\n<exists>\n1\n'
        '"TextTier"\n"points"\n0\n1\n1\n0.5\n"a"\n',
        "no interval tier (tiers: 'points')",
    ),
    ("laugh.txt", "0 1 a\n", "unknown laugh request format (suffix '.txt')"),
]


def _write(path: Path, content: str | bytes) -> None:
    if isinstance(content, str):
        path.write_text(content, encoding="utf-8")
    else:
        path.write_bytes(content)


@pytest.mark.parametrize(
    ("name", "content", "message"),
    BAD_FILES,
    ids=[f"{n}-{i}" for i, (n, *_) in enumerate(BAD_FILES)],
)
def test_bad_files(tmp_path: Path, name: str, content: str | bytes, message: str) -> None:
    path = tmp_path / name
    _write(path, content)
    with pytest.raises(SynthesisError) as error:
        read_request(path)
    text = str(error.value)
    assert text.startswith(f"{path}: ")
    assert message in text
    assert "\n" not in text


def _greta(folder: Path, **files: str | bytes | None) -> Path:
    """A good Greta folder of two phonemes (0.2 s) with ``files`` replaced (None: deleted)."""
    folder.mkdir()
    contents: dict[str, str | bytes | None] = {
        greta.PHONEMES_FILE: "12 1\n",
        greta.DURATIONS_FILE: "3 2\n",
        greta.PITCH_FILE: " ".join(["220"] * 20),
        greta.ENERGY_FILE: " ".join(["0.01"] * 20),
    }
    contents.update({name.replace("_", "."): value for name, value in files.items()})
    for name, content in contents.items():
        if content is not None:
            _write(folder / name, content)
    return folder


BAD_GRETA: list[tuple[dict[str, str | bytes | None], str, str]] = [
    ({"phoSeqIndex0_txt": "12 15"}, "phoSeqIndex0.txt", "value 2 is not an index 1..14 (15)"),
    ({"phoSeqIndex0_txt": "0 1"}, "phoSeqIndex0.txt", "not an index 1..14 (0)"),
    ({"phoSeqIndex0_txt": "12 a"}, "phoSeqIndex0.txt", "phoneme index 2 is not an integer ('a')"),
    ({"phoSeqIndex0_txt": "12"}, "", "has 2 durations but phoSeqIndex0.txt has 1"),
    ({"durSeq0_txt": "0 0"}, "durSeq0.txt", "every duration is 0 frames"),
    ({"durSeq0_txt": "3 -2"}, "durSeq0.txt", "duration 2 must be >= 0 frames (-2)"),
    ({"durSeq0_txt": "3 2.5"}, "durSeq0.txt", "duration 2 is not an integer ('2.5')"),
    ({"durSeq0_txt": "3 20000"}, "", "longer than 600 s"),
    ({"durSeq0_txt": None}, "durSeq0.txt", "no such file"),
    ({"phoSeqIndex0_txt": None}, "phoSeqIndex0.txt", "no such file"),
    ({"energyFeature_txt": None}, "energyFeature.txt", "no such file"),
    ({"pitchFeature_txt": "220 nan"}, "pitchFeature.txt", "pitch 2 is not finite ('nan')"),
    ({"pitchFeature_txt": "220 -5"}, "pitchFeature.txt", "pitch 2 must be >= 0 (-5.0)"),
    ({"pitchFeature_txt": "220 " * 19}, "", "pitchFeature.txt has 19 values but"),
    ({"pitchFeature_txt": "1 " * 90, "energyFeature_txt": "1 " * 90}, "", "exceeds 0.5 s"),
    ({"durSeq0_txt": b"\x00\x01\x02"}, "durSeq0.txt", "not a text file"),
    ({"energyFeature_txt": ""}, "energyFeature.txt", "the file is empty"),
]


@pytest.mark.parametrize(("files", "where", "message"), BAD_GRETA)
def test_bad_greta_folders(
    tmp_path: Path, files: dict[str, str | bytes | None], where: str, message: str
) -> None:
    folder = _greta(tmp_path / "laugh", **files)
    with pytest.raises(SynthesisError) as error:
        read_request(folder)
    text = str(error.value)
    assert text.startswith(f"{folder / where}: " if where else f"{folder}: ")
    assert message in text


def test_greta_without_prosody(tmp_path: Path) -> None:
    folder = _greta(tmp_path / "laugh", pitchFeature_txt=None, energyFeature_txt=None)
    request = read_request(folder)
    assert request.labels == ("a", "silence")
    assert request.prosody is None


@pytest.mark.parametrize("name", ["missing.json", "missing.lab", "missing.TextGrid", "missing"])
def test_missing_input(tmp_path: Path, name: str) -> None:
    with pytest.raises(SynthesisError, match=r"missing\S*: no such file"):
        read_request(tmp_path / name)


def _read_any(path: Path) -> None:
    """The reader contract: a request, or a SynthesisError naming the file; nothing else."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SynthesisWarning)
        try:
            request = read_request(path)
        except SynthesisError as error:
            message = str(error)
        else:
            message = str(path)
            assert isinstance(request, LaughRequest)
    assert message.startswith(str(path))


@pytest.mark.parametrize("name", ["x.json", "x.lab", "x.TextGrid"])
@FUZZ
@given(data=st.binary(max_size=3000))
def test_any_bytes(tmp_path: Path, name: str, data: bytes) -> None:
    path = tmp_path / name
    path.write_bytes(data)
    _read_any(path)


@FUZZ
@given(files=st.lists(st.one_of(st.none(), st.binary(max_size=300)), min_size=4, max_size=4))
def test_any_greta_bytes(tmp_path: Path, files: list[bytes | None]) -> None:
    folder = tmp_path / "greta"
    folder.mkdir(exist_ok=True)
    names = [greta.PHONEMES_FILE, greta.DURATIONS_FILE, greta.PITCH_FILE, greta.ENERGY_FILE]
    for name, content in zip(names, files, strict=True):
        (folder / name).unlink(missing_ok=True)
        if content is not None:
            (folder / name).write_bytes(content)
    _read_any(folder)


LABELS = st.one_of(st.sampled_from([*PHONEMES, "sil", "SIL", ""]), st.text(max_size=8))
NUMBERS = st.one_of(
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["nan", "inf", "-0", "1e400", "0x10", "", "1,5", "٣"]),
)


@FUZZ
@given(rows=st.lists(st.tuples(NUMBERS, NUMBERS, LABELS), max_size=12), cut=st.integers(0, 400))
def test_valid_looking_htk(
    tmp_path: Path, rows: list[tuple[object, object, str]], cut: int
) -> None:
    text = "".join(f"{start} {end} {label}\n" for start, end, label in rows)
    path = tmp_path / "x.lab"
    path.write_text(text[: len(text) - cut] if cut < len(text) else text, encoding="utf-8")
    _read_any(path)


FINITE_TIMES = st.lists(st.floats(-1, 700), min_size=1, max_size=10)
TIMES = (
    FINITE_TIMES
    | FINITE_TIMES.map(sorted)  # sorted times tile often enough to reach the model
    | st.lists(st.floats(-1, 700) | st.sampled_from([math.nan, math.inf]), min_size=1)
)


@FUZZ
@given(
    times=TIMES,
    labels=st.lists(LABELS, min_size=1, max_size=10),
    short=st.booleans(),
    cut=st.integers(0, 2000) | st.just(0),
)
def test_valid_looking_textgrid(
    tmp_path: Path, times: list[float], labels: list[str], short: bool, cut: int
) -> None:
    boundaries = [0.0, *times]
    n = min(len(labels), len(boundaries) - 1)
    request_text = _textgrid_text(boundaries[: n + 1], labels[:n], short=short)
    path = tmp_path / "x.TextGrid"
    path.write_text(request_text[: max(len(request_text) - cut, 0)], encoding="utf-8")
    _read_any(path)


def _textgrid_text(boundaries: list[float], labels: list[str], *, short: bool) -> str:
    """A TextGrid written by hand (praatio refuses the bad times this test wants)."""
    end = boundaries[-1]
    quoted = [label.replace('"', '""') for label in labels]
    if short:
        head = f'File type = "ooTextFile"\nObject class = "TextGrid"\n\n0\n{end}\n<exists>\n1\n'
        body = f'"IntervalTier"\n"phones"\n0\n{end}\n{len(labels)}\n'
        rows = [
            f'{a}\n{b}\n"{q}"\n'
            for a, b, q in zip(boundaries[:-1], boundaries[1:], quoted, strict=True)
        ]
        return head + body + "".join(rows)
    head = (
        f'File type = "ooTextFile"\nObject class = "TextGrid"\n\nxmin = 0\nxmax = {end}\n'
        f"tiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n"
        f'        class = "IntervalTier"\n        name = "phones"\n        xmin = 0\n'
        f"        xmax = {end}\n        intervals: size = {len(labels)}\n"
    )
    rows = [
        f"        intervals [{i}]:\n            xmin = {a}\n            xmax = {b}\n"
        f'            text = "{q}"\n'
        for i, (a, b, q) in enumerate(
            zip(boundaries[:-1], boundaries[1:], quoted, strict=True), start=1
        )
    ]
    return head + "".join(rows)


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.floats() | st.integers() | st.text(max_size=5),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.sampled_from(["label", "duration", "rate", "pitch"]), children)
    ),
    max_leaves=20,
)


@FUZZ
@given(
    phonemes=st.lists(
        st.fixed_dictionaries({"label": LABELS, "duration": NUMBERS | JSON_VALUES}), max_size=8
    ),
    prosody=st.one_of(
        JSON_VALUES,
        st.fixed_dictionaries(
            {
                "rate": NUMBERS,
                "pitch": st.lists(st.floats(allow_nan=True), max_size=50),
                "energy": st.lists(st.floats(0, 1), max_size=50),
            }
        ),
    ),
    intensity=NUMBERS | JSON_VALUES,
)
def test_valid_looking_json(
    tmp_path: Path, phonemes: list[object], prosody: object, intensity: object
) -> None:
    path = tmp_path / "x.json"
    path.write_text(
        json.dumps({"phonemes": phonemes, "prosody": prosody, "intensity": intensity}),
        encoding="utf-8",
    )
    _read_any(path)


@FUZZ
@given(
    indices=st.lists(st.integers(-2, 16), max_size=8),
    frames=st.lists(st.integers(-2, 20000), max_size=8),
    pitch=st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=80),
    energy=st.lists(st.floats(-1, 1), max_size=80),
)
def test_valid_looking_greta(
    tmp_path: Path, indices: list[int], frames: list[int], pitch: list[float], energy: list[float]
) -> None:
    folder = tmp_path / "greta"
    folder.mkdir(exist_ok=True)
    files: list[tuple[str, list[int] | list[float]]] = [
        (greta.PHONEMES_FILE, indices),
        (greta.DURATIONS_FILE, frames),
        (greta.PITCH_FILE, pitch),
        (greta.ENERGY_FILE, energy),
    ]
    for name, values in files:
        (folder / name).write_text(" ".join(str(v) for v in values), encoding="utf-8")
    _read_any(folder)
