"""laughlab's own animation files: ``.json`` (readable) and ``.npz`` (compact, no pickles).

JSON: ``{"format": "laughlab-animation", "version": 1, "fps": 25.0,
"channels": [{"name": "open_jaw", "unit": "MNS"}, ...], "values": [[...], ...]}``.
NPZ: arrays ``format``, ``version``, ``fps``, ``names``, ``units``, ``values`` [T, C].
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from synthesis.errors import SynthesisError
from synthesis.model import Animation, Channel

FORMAT_NAME = "laughlab-animation"
FORMAT_VERSION = 1


def write_json(animation: Animation, path: Path) -> None:
    data = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "fps": animation.fps,
        "channels": [{"name": c.name, "unit": c.unit} for c in animation.channels],
        "values": np.round(animation.values, 6).tolist(),
    }
    path.write_text(json.dumps(data, separators=(",", ":")) + "\n", encoding="utf-8")


def read_json(path: Path) -> Animation:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise SynthesisError(f"{path}: not a laughlab animation JSON ({error})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT_NAME:
        found = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise SynthesisError(f"{path}: not a laughlab animation (format={found!r})")
    try:
        channels = tuple(Channel(str(c["name"]), str(c["unit"])) for c in data["channels"])
        values = np.array(data["values"], dtype=float).reshape(-1, len(channels))
        return Animation(float(data["fps"]), channels, values)
    except (KeyError, TypeError, ValueError) as error:
        raise SynthesisError(f"{path}: malformed laughlab animation ({error})") from None


def write_npz(animation: Animation, path: Path) -> None:
    with path.open("wb") as handle:
        np.savez_compressed(
            handle,
            format=np.array(FORMAT_NAME),
            version=np.array(FORMAT_VERSION),
            fps=np.array(animation.fps),
            names=np.array(animation.names),
            units=np.array([c.unit for c in animation.channels]),
            values=animation.values.astype(np.float32),
        )


def read_npz(path: Path) -> Animation:
    try:
        with np.load(path, allow_pickle=False) as data:
            if "format" not in data or str(data["format"]) != FORMAT_NAME:
                raise SynthesisError(f"{path}: not a laughlab animation .npz")
            names = [str(n) for n in data["names"]]
            units = [str(u) for u in data["units"]]
            values = np.asarray(data["values"], dtype=float)
            fps = float(data["fps"])
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as error:
        raise SynthesisError(f"{path}: unreadable animation .npz ({error})") from None
    channels = tuple(Channel(n, u) for n, u in zip(names, units, strict=True))
    return Animation(fps, channels, values)
