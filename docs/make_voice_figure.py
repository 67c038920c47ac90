"""Regenerate ``docs/images/laugh-voices.png`` and ``docs/images/laugh-unvoiced.png``.

The first: the same laugh (inhalation onset, six /h/-a calls, final inhalation, no prosody
given) rendered by the female and the male voice at intensity 0.3 (a titter) and 0.9 (a hearty
laugh), in a small room as the agent plays it. The second: a snort laugh (nasal bursts, ``ne``)
and a grunt laugh (closed-mouth pulses, ``grunt``) in both voices. Each panel is a narrow-band
spectrogram with Praat's pitch (white dots) and the waveform above it.

Usage: ``python docs/make_voice_figure.py [--out PNG] [--unvoiced-out PNG] [--wav-dir DIR]``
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

from synthesis import LaughRequest, Phoneme
from synthesis.audio import write_wav
from synthesis.voice import synthesize_laugh
from synthesis.voice.speed import typical_laugh

SAMPLE_RATE = 44100
DEFAULT_OUT = Path(__file__).parent / "images" / "laugh-voices.png"
UNVOICED_OUT = Path(__file__).parent / "images" / "laugh-unvoiced.png"
VOICES = ("female", "male")
INTENSITIES = (0.3, 0.9)
_PAUSE = Phoneme("silence", 0.1)
SNORT = LaughRequest(
    (*(Phoneme("ne", 0.14), _PAUSE) * 5, Phoneme("fricative", 0.35)), intensity=0.6
)
"""Five nasal bursts and an inhalation."""
GRUNT = LaughRequest(
    (*(Phoneme("fricative", 0.05), Phoneme("grunt", 0.12), _PAUSE) * 5, Phoneme("fricative", 0.35)),
    intensity=0.6,
)
"""Five closed-mouth grunts, each on a breath, and an inhalation."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--unvoiced-out", type=Path, default=UNVOICED_OUT)
    parser.add_argument("--wav-dir", type=Path, help="also write the laughs as WAV files")
    args = parser.parse_args()
    _unvoiced_figure(args.unvoiced_out, args.wav_dir)
    phonemes = typical_laugh().phonemes
    figure, axes = plt.subplots(
        4, 2, figsize=(13, 8), sharex=True, gridspec_kw={"height_ratios": [1, 3, 1, 3]}
    )
    for column, voice in enumerate(VOICES):
        for row, intensity in enumerate(INTENSITIES):
            request = LaughRequest(phonemes, intensity=intensity)
            samples = synthesize_laugh(request, sample_rate=SAMPLE_RATE, voice=voice)
            _panel(axes[2 * row, column], axes[2 * row + 1, column], samples)
            axes[2 * row, column].set_title(f"{voice} voice, intensity {intensity}")
            if args.wav_dir:
                args.wav_dir.mkdir(parents=True, exist_ok=True)
                write_wav(args.wav_dir / f"{voice}-{intensity}.wav", samples, SAMPLE_RATE)
    for axes_row in axes[-1]:
        axes_row.set_xlabel("time (s)")
    figure.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


def _unvoiced_figure(out: Path, wav_dir: Path | None) -> None:
    figure, axes = plt.subplots(
        4, 2, figsize=(13, 8), sharex=True, gridspec_kw={"height_ratios": [1, 3, 1, 3]}
    )
    for column, voice in enumerate(VOICES):
        for row, (name, request) in enumerate((("snort", SNORT), ("grunt", GRUNT))):
            samples = synthesize_laugh(request, sample_rate=SAMPLE_RATE, voice=voice)
            _panel(axes[2 * row, column], axes[2 * row + 1, column], samples)
            axes[2 * row, column].set_title(f"{voice} voice, a {name} laugh")
            if wav_dir:
                wav_dir.mkdir(parents=True, exist_ok=True)
                write_wav(wav_dir / f"{voice}-{name}.wav", samples, SAMPLE_RATE)
    for axes_row in axes[-1]:
        axes_row.set_xlabel("time (s)")
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=100)
    print(f"wrote {out}")


def _panel(wave_axes: plt.Axes, axes: plt.Axes, samples: np.ndarray) -> None:
    times = np.arange(samples.size) / SAMPLE_RATE
    wave_axes.plot(times, samples, linewidth=0.3, color="black")
    wave_axes.set_ylim(-0.5, 0.5)
    frequencies, frame_times, power = signal.spectrogram(
        samples, SAMPLE_RATE, window="hann", nperseg=2048, noverlap=2048 - 128
    )
    decibels = 10 * np.log10(power + 1e-14)
    top = 10 * np.log10(1e-4)  # the same colour scale in every panel, so loudness compares
    axes.pcolormesh(
        frame_times, frequencies, decibels, shading="auto", cmap="magma", vmin=top - 75, vmax=top
    )
    axes.set_ylim(0, 8000)
    axes.set_ylabel("Hz")
    pitch = parselmouth.Sound(samples, SAMPLE_RATE).to_pitch(
        time_step=0.01, pitch_floor=75, pitch_ceiling=1000
    )
    measured = pitch.selected_array["frequency"]
    measured[measured == 0] = np.nan
    axes.plot(pitch.xs(), measured, "o", color="white", markersize=2)


if __name__ == "__main__":
    main()
