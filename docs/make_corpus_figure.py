"""Draw one simulated corpus episode: spectrogram with Praat's pitch, segments, and motion.

python docs/make_corpus_figure.py CORPUS_DIR [EPISODE_ID] [--out docs/images/simulated-episode.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from synthesis.audio import read_audio
from synthesis.corpus import open_corpus


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("corpus", type=Path)
    parser.add_argument("episode", nargs="?", default=None)
    parser.add_argument("--out", type=Path, default=Path("docs/images/simulated-episode.png"))
    args = parser.parse_args()
    corpus = open_corpus(args.corpus)
    entries = [e for e in corpus.entries if args.episode in (None, e.id)]
    entry = max(entries[:12], key=lambda e: e.intensity) if args.episode is None else entries[0]
    episode = next(ep for ep in corpus.episodes() if ep.id == entry.id)
    samples, rate = read_audio(episode.audio_path)
    prosody, motion = episode.request.prosody, episode.motion
    assert prosody is not None
    fig, axes = plt.subplots(4, 1, figsize=(11, 9), sharex=True, height_ratios=[3, 1.6, 1.6, 1.6])
    axes[0].specgram(samples, NFFT=512, Fs=rate, noverlap=384, cmap="magma", vmin=-140)
    axes[0].set_ylim(0, 6000)
    axes[0].set_ylabel("Hz")
    pitch = np.where(prosody.pitch > 0, prosody.pitch, np.nan)
    t_prosody = np.arange(prosody.n_frames) / prosody.rate
    axes[0].plot(t_prosody, pitch * 5, color="cyan", lw=1.5, label="Praat F0 × 5")
    axes[0].legend(loc="upper right")
    bounds = episode.request.boundaries
    for k, label in enumerate(episode.request.labels):
        for ax in axes:
            ax.axvline(bounds[k], color="0.6", lw=0.5)
        axes[0].text(
            (bounds[k] + bounds[k + 1]) / 2, 5600, label, ha="center", fontsize=7, color="w"
        )
    t = np.arange(motion.n_frames) / motion.fps
    axes[1].plot(t, motion.column("open_jaw"), label="open_jaw")
    axes[1].plot(t, motion.column("stretch_l_cornerlip"), label="stretch_l_cornerlip")
    axes[1].plot(t, motion.column("raise_l_cornerlip"), label="raise_l_cornerlip")
    axes[1].set_ylabel("FAPU")
    axes[2].plot(t, motion.column("head_pitch"), label="head_pitch")
    axes[2].plot(t, motion.column("head_yaw"), label="head_yaw")
    axes[2].plot(t, motion.column("head_roll"), label="head_roll")
    axes[2].set_ylabel("rad")
    for name in ("raise_l_i_eyebrow", "raise_l_o_eyebrow", "squeeze_l_eyebrow"):
        axes[3].plot(t, motion.column(name), label=name)
    axes[3].set_ylabel("FAPU")
    axes[3].set_xlabel("time (s)")
    for ax in axes[1:]:
        ax.legend(loc="upper right", fontsize=7)
    title = f"simulated episode {episode.id} (intensity {episode.request.intensity:.2f})"
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
