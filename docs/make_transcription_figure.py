"""Regenerate ``docs/images/transcribed-laugh.png``: a laugh recording and its transcription.

The recording is a laugh the transcriber never heard — laughlab's male voice on a request of
this script's own, then changed by ``OTHER_VOICE`` of :mod:`synthesis.evaluation.transcription`
(lower and longer, a brighter microphone, pink noise, clipped, a DC offset, 44.1 kHz) — so the
figure shows the transcriber on another voice. Over its spectrogram: Praat's F0 (white dots),
the true segments (top strip) and the shipped model's transcription (bottom strip).

Usage: ``python docs/make_transcription_figure.py [--out PNG] [--wav WAV]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy import signal

from synthesis.audio import resample, write_wav
from synthesis.bundle import default_model
from synthesis.evaluation.transcription import OTHER_VOICE
from synthesis.model import LaughRequest, Phoneme
from synthesis.perform import perform
from synthesis.phonemes import PHONEMES
from synthesis.transcription import transcribe
from synthesis.transcription.augment import change_voice

RATE = 44100
DEFAULT_OUT = Path(__file__).parent / "images" / "transcribed-laugh.png"
LAUGH = [
    ("silence", 0.25), ("fricative", 0.3), ("silence", 0.1), ("fricative", 0.06), ("a", 0.13),
    ("silence", 0.08), ("fricative", 0.05), ("a", 0.12), ("silence", 0.07), ("fricative", 0.05),
    ("a", 0.11), ("silence", 0.09), ("plosive", 0.04), ("e", 0.1), ("silence", 0.1),
    ("nasal", 0.16), ("silence", 0.2), ("ne", 0.3), ("silence", 0.25),
]  # fmt: skip
COLOURS = plt.get_cmap("tab20")


def _strip(axes: plt.Axes, segments: list[tuple[float, float, str]], top: float) -> None:
    for start, end, label in segments:
        colour = COLOURS(PHONEMES.index(label) % 20)
        axes.axvspan(start, end, ymin=top, ymax=top + 0.07, color=colour, alpha=0.9, lw=0)
        if end - start > 0.045:
            short = "sil" if label == "silence" else label[:4]
            axes.text((start + end) / 2, (top + 0.035) * 8000, short, ha="center",
                      va="center", fontsize=6.5, color="black")  # fmt: skip
    for start, _, _ in segments[1:]:
        axes.axvline(start, ymin=top, ymax=top + 0.07, color="white", linewidth=0.6)


def _intervals(request: LaughRequest) -> list[tuple[float, float, str]]:
    edges = request.boundaries
    return [(edges[i], edges[i + 1], p.label) for i, p in enumerate(request.phonemes)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--wav", type=Path, help="also write the recording, to listen to")
    args = parser.parse_args()
    truth = LaughRequest(tuple(Phoneme(label, d) for label, d in LAUGH), intensity=0.8)
    dry = perform(truth, None, sample_rate=16000, seed=11, voice="male").voice()
    changed = change_voice(dry, 16000, OTHER_VOICE, seed=0)
    recording = resample(changed, 16000, RATE).astype(np.float64)
    decoded = transcribe(recording, RATE, default_model().require_transcriber())
    stretched = [(s / OTHER_VOICE.factor, e / OTHER_VOICE.factor, lab) for s, e, lab in
                 _intervals(truth)]  # fmt: skip
    figure, axes = plt.subplots(figsize=(11, 4.6))
    frequencies, times, power = signal.spectrogram(
        recording - recording.mean(), RATE, window="hann", nperseg=1024, noverlap=1024 - 220
    )
    decibels = 10 * np.log10(power + 1e-14)
    axes.pcolormesh(times, frequencies, decibels, shading="auto", cmap="magma",
                    vmin=decibels.max() - 75, vmax=decibels.max())  # fmt: skip
    assert decoded.prosody is not None
    pitch = np.where(decoded.prosody.pitch > 0, decoded.prosody.pitch, np.nan)
    axes.plot(np.arange(pitch.size) / 100, pitch, "o", color="white", markersize=2)
    _strip(axes, stretched, 0.92)
    _strip(axes, _intervals(decoded), 0.83)
    axes.text(0.01, 0.955 * 8000, "true", color="white", fontsize=7, ha="left", va="center",
              transform=axes.get_yaxis_transform())  # fmt: skip
    axes.set_ylim(0, 8000)
    axes.set_xlim(0, recording.size / RATE)
    axes.set_xlabel("time (s)")
    axes.set_ylabel("frequency (Hz)")
    axes.set_title(
        "A laugh the transcriber never heard (another voice, microphone and room): "
        "true segments (top), transcribed (below), Praat F0 (dots)",
        fontsize=9,
    )
    figure.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=110)
    if args.wav:
        write_wav(args.wav, recording, RATE)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
