"""Regenerate ``docs/images/laugh-spectrogram.png``: a typical synthesized laugh, looked at.

The laugh (inhalation onset, six /h/-a calls, final inhalation) is rendered by
:func:`synthesis.voice.synthesize_laugh` without prosody, so it shows the natural contour. The
figure has the waveform, a narrow-band spectrogram with Praat's pitch track (white dots) over the
requested contour (dashed), and the phoneme labels.

Usage: ``python docs/make_spectrogram.py [--out PNG] [--wav WAV] [--seed N]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import parselmouth
from scipy import signal

from synthesis.audio import write_wav
from synthesis.voice import natural_prosody, synthesize_laugh
from synthesis.voice.speed import typical_laugh

SAMPLE_RATE = 44100
DEFAULT_OUT = Path(__file__).parent / "images" / "laugh-spectrogram.png"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--wav", type=Path, help="also write the laugh as WAV, to listen to")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    request = typical_laugh()
    samples = synthesize_laugh(request, sample_rate=SAMPLE_RATE, seed=args.seed)
    requested = natural_prosody(request.phonemes, intensity=request.intensity, seed=args.seed)
    pitch = parselmouth.Sound(samples, SAMPLE_RATE).to_pitch(
        time_step=0.01, pitch_floor=75, pitch_ceiling=1000
    )
    figure, (wave_axes, axes) = plt.subplots(
        2, 1, figsize=(11, 6), sharex=True, gridspec_kw={"height_ratios": [1, 3]}
    )
    times = np.arange(samples.size) / SAMPLE_RATE
    wave_axes.plot(times, samples, linewidth=0.4, color="black")
    wave_axes.set_ylabel("amplitude")
    wave_axes.set_title("laughlab voice: inhalation, six /h/-a calls, inhalation (intensity 0.8)")
    frequencies, frame_times, power = signal.spectrogram(
        samples, SAMPLE_RATE, window="hann", nperseg=2048, noverlap=2048 - 128
    )
    decibels = 10 * np.log10(power + 1e-14)
    axes.pcolormesh(
        frame_times, frequencies, decibels, shading="auto", cmap="magma",
        vmin=decibels.max() - 70, vmax=decibels.max(),
    )  # fmt: skip
    axes.set_ylim(0, 8000)
    axes.set_ylabel("frequency (Hz)")
    axes.set_xlabel("time (s)")
    frame_centres = np.arange(requested.n_frames) / requested.rate
    wanted = np.where(requested.pitch > 0, requested.pitch, np.nan)
    measured = pitch.selected_array["frequency"]
    measured[measured == 0] = np.nan
    axes.plot(pitch.xs(), measured, "o", color="white", markersize=3.5, label="Praat F0")
    axes.plot(frame_centres, wanted, "-", color="cyan", linewidth=1.0, label="requested F0")
    for start, phoneme in zip(request.boundaries[:-1], request.phonemes, strict=True):
        axes.axvline(start, color="white", linewidth=0.3, alpha=0.5)
        label = "h" if phoneme.label == "fricative" and phoneme.duration < 0.2 else phoneme.label
        axes.text(start + 0.005, 7600, label[:4], color="white", fontsize=7)
    axes.legend(loc="upper right", fontsize=8, facecolor="black", labelcolor="white")
    figure.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=110)
    if args.wav:
        write_wav(args.wav, samples, SAMPLE_RATE)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
