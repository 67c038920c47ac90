"""The model file: round trips, the shipped default, and refusal of damaged or foreign files."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

from synthesis import LaughRequest, Phoneme, SynthesisError
from synthesis.bundle import (
    BUNDLE_VERSION,
    DEFAULT_MODEL,
    LaughModel,
    default_model,
    load_bundle,
    load_model,
    save_bundle,
    save_model,
)


@pytest.fixture
def sections(rng: np.random.Generator) -> dict[str, dict[str, np.ndarray]]:
    return {
        "lipjaw": {"W": rng.normal(size=(3, 4)), "context": np.array("prosody")},
        "body": {"gain": np.array(2.5), "count": np.arange(4)},
    }


def test_generic_sections_round_trip(tmp_path: Path, sections: dict) -> None:
    path = save_bundle(tmp_path / "m.npz", sections, {"episodes": 3, "corpus": "c"})
    loaded, meta = load_bundle(path)
    assert meta == {"episodes": 3, "corpus": "c"}
    assert loaded.keys() == sections.keys()
    for name, arrays in sections.items():
        for key, value in arrays.items():
            np.testing.assert_array_equal(loaded[name][key], value)
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary file left behind


def test_objects_cannot_be_stored(tmp_path: Path) -> None:
    with pytest.raises(SynthesisError, match="without pickles"):
        save_bundle(tmp_path / "m.npz", {"x": {"a": np.array([{"k": 1}], dtype=object)}}, {})
    with pytest.raises(SynthesisError, match="section name"):
        save_bundle(tmp_path / "m.npz", {"a/b": {"x": np.zeros(2)}}, {})
    assert not (tmp_path / "m.npz").exists()


def test_truncated_file_is_refused_with_its_name(tmp_path: Path, sections: dict) -> None:
    path = save_bundle(tmp_path / "m.npz", sections, {})
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(SynthesisError, match=r"m\.npz: .*(corrupt|truncated|not a laughlab)"):
        load_bundle(path)


def test_corrupt_member_is_refused(tmp_path: Path, sections: dict) -> None:
    path = save_bundle(tmp_path / "m.npz", sections, {})
    data = bytearray(path.read_bytes())
    middle = len(data) // 3
    data[middle : middle + 40] = bytes(40)  # inside a compressed member
    path.write_bytes(bytes(data))
    with pytest.raises(SynthesisError, match=r"m\.npz"):
        load_bundle(path)


@pytest.mark.parametrize(
    "content",
    [b"", b"hello, this is text\n", bytes(range(256)) * 4],
    ids=["empty", "text", "binary"],
)
def test_foreign_bytes_are_refused(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "model.npz"
    path.write_bytes(content)
    with pytest.raises(SynthesisError, match=r"model\.npz: "):
        load_bundle(path)


def test_foreign_npz_and_npy_are_refused(tmp_path: Path) -> None:
    other = tmp_path / "other.npz"
    np.savez(other, weights=np.zeros(3))
    with pytest.raises(SynthesisError, match=r"other\.npz: not a laughlab model file"):
        load_bundle(other)
    bare = tmp_path / "bare.npy"
    np.save(bare, np.zeros(3))
    with pytest.raises(SynthesisError, match=r"bare\.npy: not a laughlab model file"):
        load_bundle(bare)
    pickled = tmp_path / "pickled.npy"
    np.save(pickled, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(SynthesisError, match=r"pickled\.npy: not a laughlab model file"):
        load_bundle(pickled)
    archive = tmp_path / "archive.npz"
    with zipfile.ZipFile(archive, "w") as handle:
        handle.writestr("readme.txt", "not arrays")
    with pytest.raises(SynthesisError, match=r"archive\.npz"):
        load_bundle(archive)


def test_missing_file_and_other_version(tmp_path: Path, sections: dict) -> None:
    with pytest.raises(SynthesisError, match=r"absent\.npz: no such model file"):
        load_bundle(tmp_path / "absent.npz")
    path = tmp_path / "future.npz"
    np.savez(path, format=np.array("laughlab-model"), version=np.array(BUNDLE_VERSION + 1))
    with pytest.raises(SynthesisError, match=r"future\.npz: model file version 2"):
        load_bundle(path)


def test_default_model_is_shipped_small_and_cached() -> None:
    assert DEFAULT_MODEL.is_file()
    assert DEFAULT_MODEL.stat().st_size < 5 * 2**20
    model = default_model()
    assert isinstance(model, LaughModel)
    assert default_model() is model
    assert model.meta["simulated"]["seed"] == 2014
    assert model.lipjaw.counts_.sum() > 5000
    assert model.headbrow.n_segments > 1000


def test_laugh_model_round_trip(tmp_path: Path) -> None:
    model = default_model()
    path = save_model(model, tmp_path / "copy.npz")
    copy = load_model(path)
    assert copy.meta == dict(model.meta)
    assert copy.body == model.body
    np.testing.assert_array_equal(copy.headbrow.frames, model.headbrow.frames)
    request = LaughRequest((Phoneme("fricative", 0.08), Phoneme("a", 0.14), Phoneme("e", 0.1)))
    for smoother in ("boundary", "mlpg"):
        np.testing.assert_array_equal(
            copy.lipjaw.predict(request, fps=60.0, smoother=smoother).values,
            model.lipjaw.predict(request, fps=60.0, smoother=smoother).values,
        )


def test_model_with_a_damaged_section_names_file_and_section(tmp_path: Path) -> None:
    model = default_model()
    sections = {
        "lipjaw": {**model.lipjaw.to_arrays(), "mu": np.zeros(3)},
        "headbrow": model.headbrow.to_arrays(),
        "body": model.body.to_arrays(),
    }
    path = save_bundle(tmp_path / "bad.npz", sections, {})
    with pytest.raises(SynthesisError, match=r"bad\.npz: lipjaw section: .*'mu'"):
        load_model(path)
    del sections["headbrow"]
    path = save_bundle(tmp_path / "partial.npz", sections, {})
    with pytest.raises(
        SynthesisError, match=r"partial\.npz: model file lacks sections \['headbrow'\]"
    ):
        load_model(path)
