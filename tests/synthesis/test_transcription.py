"""Transcription: the HSMM decoder, the transcriber's file section, recordings, held-out scores."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.io import wavfile

from synthesis.bundle import LaughModel, load_model, save_model
from synthesis.corpus import open_corpus, simulate_corpus
from synthesis.errors import SynthesisError
from synthesis.evaluation.transcription import (
    EnergyPitchBaseline,
    Labelled,
    boundary_hits,
    corpus_items,
    fit_on,
    frame_labels,
    leave_one_group_out,
)
from synthesis.io import read_recording, read_request, write_request
from synthesis.model import LaughRequest, Phoneme
from synthesis.phonemes import VOICED
from synthesis.transcription import Transcriber, transcribe, viterbi_segments


@pytest.fixture(scope="module")
def corpus(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small simulated corpus: 16 episodes of 4 subjects (two voices)."""
    return simulate_corpus(tmp_path_factory.mktemp("corpus") / "c", seed=7, episodes=16)


@pytest.fixture(scope="module")
def items(corpus: Path) -> list[Labelled]:
    """The corpus's episodes (and their changed copies) as features and true segments."""
    return corpus_items(corpus)


@pytest.fixture(scope="module")
def transcriber(items: list[Labelled]) -> Transcriber:
    return fit_on(items)


def _episode_audio(corpus: Path, index: int = 0) -> tuple[np.ndarray, int, LaughRequest]:
    from synthesis.audio import read_audio

    episode = list(open_corpus(corpus).episodes())[index]
    samples, rate = read_audio(episode.audio_path)
    return samples, round(rate), episode.request


def _write(path: Path, samples: np.ndarray, rate: int) -> Path:
    wavfile.write(path, rate, np.round(np.clip(samples, -1, 1) * 32767).astype(np.int16))
    return path


# --- the decoder -------------------------------------------------------------------------


def test_viterbi_finds_the_segments_the_emissions_show() -> None:
    truth = [(0, 30, 0), (30, 50, 1), (50, 90, 2), (90, 100, 0)]
    emission = np.full((100, 3), -5.0)
    for start, end, label in truth:
        emission[start:end, label] = 0.0
    durations = np.log(np.full((3, 60), 1 / 60))
    transitions = np.log(np.full((3, 3), 1 / 3))
    found = viterbi_segments(emission, durations, transitions, np.log(np.full(3, 1 / 3)))
    assert found == truth


def test_viterbi_durations_outvote_weak_emissions() -> None:
    # Frames favour class 1 in the middle only slightly; class 1 cannot last under 20 frames.
    emission = np.zeros((40, 2))
    emission[15:20, 1] = 0.5
    durations = np.full((2, 40), np.log(1 / 40))
    durations[1, :19] = -np.inf
    transitions = np.log(np.full((2, 2), 0.5))
    found = viterbi_segments(emission, durations, transitions, np.log([0.5, 0.5]))
    assert all(label == 0 or end - start >= 20 for start, end, label in found)


@settings(max_examples=40, deadline=None)
@given(
    n_frames=st.integers(0, 120),
    longest=st.integers(1, 30),
    seed=st.integers(0, 2**31 - 1),
)
def test_viterbi_segments_tile_the_frames(n_frames: int, longest: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    emission = rng.normal(size=(n_frames, 4))
    durations = np.log(rng.dirichlet(np.ones(longest), size=4))
    transitions = np.log(rng.dirichlet(np.ones(4), size=4))
    found = viterbi_segments(emission, durations, transitions, np.log(np.full(4, 0.25)))
    ends = [0] + [end for _, end, _ in found]
    assert [start for start, _, _ in found] == ends[:-1]
    assert ends[-1] == n_frames
    assert all(0 < end - start <= longest for start, end, _ in found)


def test_boundary_hits_match_each_true_boundary_once() -> None:
    truth = np.array([10, 50])
    assert boundary_hits(truth, np.array([9, 11, 54, 80]), tolerance=4) == 2
    assert boundary_hits(truth, np.array([15]), tolerance=4) == 0


def test_baseline_knows_silence_voicing_and_nothing_else() -> None:
    features = np.zeros((6, 28))
    features[:, 0] = [-60, -60, -5, -5, -5, -5]  # level_db
    features[:, 4] = [0, 0, 1, 1, 0, 0]  # voiced
    decoded = EnergyPitchBaseline(-30.0, voiced_label=11, unvoiced_label=5).decode(features)
    assert set(decoded.tolist()) <= {0, 5, 11}


# --- the fitted transcriber --------------------------------------------------------------


@pytest.mark.slow
def test_transcription_beats_the_energy_pitch_baseline_on_held_out_subjects(
    items: list[Labelled],
) -> None:
    scores = leave_one_group_out(items)
    model, baseline = scores["transcriber"], scores["baseline"]
    assert model["frame_accuracy"] > baseline["frame_accuracy"] + 0.1
    assert model["boundary_f1"] > baseline["boundary_f1"]
    assert model["broad_accuracy"] > baseline["broad_accuracy"]
    confusion = np.array(model["confusion"]["frames"])
    assert confusion.sum() == model["frames"]


def test_the_transcriber_section_round_trips_and_is_optional(
    transcriber: Transcriber, items: list[Labelled], tmp_path: Path
) -> None:
    from synthesis.bundle import default_model

    base = default_model()
    model = LaughModel(base.lipjaw, base.headbrow, base.body, transcriber=transcriber)
    save_model(model, tmp_path / "with.npz")
    loaded = load_model(tmp_path / "with.npz").require_transcriber()
    features = items[0].features
    assert loaded.decode(features) == transcriber.decode(features)
    older = LaughModel(base.lipjaw, base.headbrow, base.body)
    save_model(older, tmp_path / "without.npz")
    reloaded = load_model(tmp_path / "without.npz")
    assert reloaded.transcriber is None
    with pytest.raises(SynthesisError, match="no transcriber"):
        reloaded.require_transcriber()


def test_a_recording_is_transcribed_alike_through_what_microphones_do(
    transcriber: Transcriber, corpus: Path
) -> None:
    from synthesis.audio import resample
    from synthesis.phonemes import PHONEMES

    samples, rate, _ = _episode_audio(corpus, 1)
    clean = transcribe(samples, rate, transcriber)
    loud = resample(samples, rate, 44100).astype(np.float64) * 3.0
    rough = np.clip(loud, -0.25, 0.25) + 0.05  # clipped, DC offset, another rate
    stereo = np.stack([rough, 0.7 * rough], axis=1)
    noisy = stereo + np.random.default_rng(1).normal(0, 1e-3, stereo.shape)
    changed = transcribe(noisy, 44100, transcriber)

    def broad(request: LaughRequest) -> np.ndarray:
        segments, start = [], 0
        for phoneme in request.phonemes:
            end = start + round(phoneme.duration * 100)
            segments.append((start, end, phoneme.label))
            start = end
        labels = frame_labels(segments, start)
        return np.array([0 if k == 0 else 1 + (PHONEMES[k] in VOICED) for k in labels])

    first, second = broad(clean), broad(changed)
    n = min(first.size, second.size)
    assert abs(first.size - second.size) <= 2
    assert np.mean(first[:n] == second[:n]) > 0.85
    assert changed.prosody is not None
    assert changed.prosody.n_frames == round(changed.duration * 100)


def test_a_thirty_second_recording_is_transcribed(transcriber: Transcriber, corpus: Path) -> None:
    samples, rate, _ = _episode_audio(corpus, 2)
    long = np.tile(samples, int(np.ceil(30 * rate / samples.size)))[: 30 * rate]
    request = transcribe(long, rate, transcriber)
    assert request.duration == pytest.approx(30.0, abs=0.01)
    assert len(request.phonemes) > 20


# --- recordings as laugh requests ----------------------------------------------------------


def test_read_request_transcribes_a_wav_unless_a_textgrid_lies_beside_it(
    transcriber: Transcriber, corpus: Path, tmp_path: Path
) -> None:
    samples, rate, truth = _episode_audio(corpus, 0)
    wav = _write(tmp_path / "laugh.wav", samples, rate)
    transcribed = read_request(wav, transcriber=transcriber)
    assert transcribed.prosody is not None
    assert transcribed.duration == pytest.approx(samples.size / rate, abs=0.01)
    write_request(LaughRequest(truth.phonemes), tmp_path / "laugh.TextGrid")
    beside = read_recording(wav, transcriber=None)
    assert beside.request.labels == truth.labels
    assert beside.request.prosody is not None
    assert len(beside.sha256) == 64


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("silent.wav", np.zeros(16000), "silent"),
        ("short.wav", np.full(400, 0.1), "shorter than"),
        ("empty.wav", np.zeros(0), "not a readable sound file"),
        ("text.wav", b"laughter, honestly", "not a readable sound file"),
        ("missing.wav", None, "no such audio file"),
    ],
)
def test_bad_recordings_are_refused_naming_the_file(
    transcriber: Transcriber, tmp_path: Path, name: str, content: object, message: str
) -> None:
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, np.ndarray):
        _write(path, content, 16000)
    with pytest.raises(SynthesisError, match=message) as error:
        read_recording(path, transcriber=transcriber)
    assert str(error.value).startswith(str(path))


def test_a_recording_without_a_transcriber_is_refused(corpus: Path, tmp_path: Path) -> None:
    samples, rate, _ = _episode_audio(corpus, 0)
    wav = _write(tmp_path / "laugh.wav", samples, rate)
    with pytest.raises(SynthesisError, match="transcriber"):
        read_request(wav)


def test_perform_plays_the_recording_itself_with_motion_on_its_prosody(
    transcriber: Transcriber, corpus: Path, tmp_path: Path
) -> None:
    from synthesis.bundle import default_model
    from synthesis.perform import perform

    samples, rate, _ = _episode_audio(corpus, 3)
    recording = read_recording(_write(tmp_path / "r.wav", samples, rate), transcriber=transcriber)
    same = perform(recording, default_model(), sample_rate=rate)
    np.testing.assert_array_equal(same.voice(), recording.samples.astype(np.float32))
    assert same.request.prosody is recording.request.prosody
    faster = perform(recording, None, sample_rate=48000)
    assert faster.voice().size == pytest.approx(samples.size * 3, abs=3)
    assert same.motion().duration == pytest.approx(recording.request.duration, abs=0.04)


def test_phonemes_of_a_transcription_are_real_segments(
    transcriber: Transcriber, corpus: Path
) -> None:
    samples, rate, _ = _episode_audio(corpus, 4)
    request = transcribe(samples, rate, transcriber)
    assert all(isinstance(p, Phoneme) and p.duration >= 0.01 for p in request.phonemes)
    labels = request.labels
    assert all(a != b for a, b in itertools.pairwise(labels))
