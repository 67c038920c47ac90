"""Draw held-out lip/jaw synthesis for one episode: the recorded jaw and lip corners, the CGM
(articulatory, boundary cross-fade and MLPG) trained without that episode's subject, and the
per-phoneme mean.

python docs/make_lipjaw_figure.py CORPUS_DIR [--out docs/images/lipjaw-heldout.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from synthesis.corpus import open_corpus
from synthesis.lipjaw import LipJawModel

CHANNELS = ("open_jaw", "stretch_l_cornerlip", "raise_l_cornerlip_o")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("corpus", type=Path)
    parser.add_argument("--out", type=Path, default=Path("docs/images/lipjaw-heldout.png"))
    args = parser.parse_args()
    corpus = open_corpus(args.corpus)
    held_out = corpus.subject_ids[0]
    others = set(corpus.subject_ids[1:])
    cgm = LipJawModel().fit(corpus.episodes(subjects=others))
    mean = LipJawModel(context="none").fit(corpus.episodes(subjects=others))
    episodes = list(corpus.episodes(subjects={held_out}))
    episode = max(episodes[:10], key=lambda e: e.request.intensity)
    fps = episode.motion.fps
    times = np.arange(episode.motion.n_frames) / fps
    fine = np.arange(round(episode.request.duration * 100)) / 100
    curves = {
        "CGM (articulatory, shipped)": cgm.predict(episode.request, fps=100),
        "CGM (boundary cross-fade)": cgm.predict(episode.request, fps=100, smoother="boundary"),
        "CGM (MLPG)": cgm.predict(episode.request, fps=100, smoother="mlpg"),
        "phoneme mean": mean.predict(episode.request, fps=100),
    }
    fig, axes = plt.subplots(len(CHANNELS), 1, figsize=(11, 7.5), sharex=True)
    bounds = episode.request.boundaries
    for axis, channel in zip(axes, CHANNELS, strict=True):
        axis.plot(
            times, episode.motion.column(channel), "k.", ms=4, label=f"recorded ({fps:g} fps)"
        )
        for (name, track), style in zip(curves.items(), ("C0-", "C1:", "C3-", "C2--"), strict=True):
            axis.plot(fine[: track.n_frames], track.column(channel), style, lw=1.4, label=name)
        for start, label in zip(bounds[:-1], episode.request.labels, strict=True):
            axis.axvline(start, color="0.85", lw=0.8, zorder=0)
            if channel == CHANNELS[-1] and label not in ("silence", "fricative"):
                axis.text(
                    start,
                    0.02,
                    label,
                    fontsize=8,
                    color="0.35",
                    transform=axis.get_xaxis_transform(),
                )
        axis.set_ylabel(f"{channel}\n(FAPU)")
    axes[0].legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize=8, ncol=4, frameon=False)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(  # the calls (voiced classes) are named along the bottom axis
        f"Held-out subject {held_out}, episode {episode.id} (intensity "
        f"{episode.request.intensity:.2f}); models trained on the other subjects"
    )
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)


if __name__ == "__main__":
    main()
