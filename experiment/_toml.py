"""Typed, located reading of a parsed TOML table: every error names the file, key and value."""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import TypeVar

from experiment.errors import ExperimentError

_T = TypeVar("_T")
_MISSING = object()


class Table:
    """A TOML table being read: typed getters with defaults, and a check for unknown keys.

    Parameters
    ----------
    data : dict
        The parsed table.
    source : Path
        The file it came from (error messages start with it).
    prefix : str
        The dotted key path of this table (``"listener"``), empty for the top level.
    """

    def __init__(self, data: dict[str, object], source: Path, prefix: str = "") -> None:
        self.data, self.source, self.prefix = data, source, prefix
        self.used: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.prefix}.{name}" if self.prefix else name

    def error(self, name: str, what: str, value: object = _MISSING) -> ExperimentError:
        shown = "" if value is _MISSING else f" ({value!r})"
        return ExperimentError(f"{self.source}: {self.key(name)} {what}{shown}")

    def raw(self, name: str, default: object = _MISSING) -> object:
        self.used.add(name)
        if name in self.data:
            return self.data[name]
        if default is _MISSING:
            raise self.error(name, "is missing")
        return default

    def has(self, name: str) -> bool:
        return name in self.data

    def table(self, name: str, *, required: bool = False) -> Table:
        value = self.raw(name, _MISSING if required else {})
        if not isinstance(value, dict):
            raise self.error(name, "must be a table", value)
        return Table(value, self.source, self.key(name))

    def tables(self, name: str) -> list[Table]:
        value = self.raw(name, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(name, "must be an array of tables ([[...]])", value)
        return [Table(v, self.source, f"{self.key(name)}[{i + 1}]") for i, v in enumerate(value)]

    def text(self, name: str, default: object = _MISSING, *, empty: bool = False) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str):
            raise self.error(name, "must be a string", value)
        if not empty and not value.strip():
            raise self.error(name, "must not be empty", value)
        return value

    def choice(self, name: str, choices: Sequence[str], default: object = _MISSING) -> str:
        value = self.text(name, default)
        if value not in choices:
            raise self.error(name, f"must be one of {', '.join(choices)}", value)
        return value

    def boolean(self, name: str, default: object = _MISSING) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.error(name, "must be true or false", value)
        return value

    def number(
        self,
        name: str,
        default: object = _MISSING,
        *,
        low: float | None = None,
        high: float | None = None,
        positive: bool = False,
    ) -> float:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(name, "must be a number", value)
        number = float(value)
        if not math.isfinite(number):
            raise self.error(name, "must be finite", value)
        if positive and number <= 0:
            raise self.error(name, "must be > 0", value)
        if (low is not None and number < low) or (high is not None and number > high):
            if low is None:
                what = f"must be at most {high:g}"
            elif high is None:
                what = f"must be at least {low:g}"
            else:
                what = f"must be from {low:g} to {high:g}"
            raise self.error(name, what, value)
        return number

    def integer(self, name: str, default: object = _MISSING, *, low: int, high: int) -> int:
        value = self.raw(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(name, "must be an integer", value)
        if not low <= value <= high:
            raise self.error(name, f"must be from {low} to {high}", value)
        return value

    def texts(
        self,
        name: str,
        default: object = _MISSING,
        *,
        length: int | None = None,
        at_least: int = 0,
    ) -> tuple[str, ...]:
        value = self.raw(name, default)
        if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
            raise self.error(name, "must be a list of non-empty strings", value)
        if length is not None and len(value) != length:
            raise self.error(name, f"must hold {length} strings, has {len(value)}", value)
        if len(value) < at_least:
            raise self.error(name, f"must hold at least {at_least} string(s)", value)
        return tuple(value)

    def path(self, name: str, *, base: Path) -> Path | None:
        """An optional path, relative to ``base`` unless absolute; ``None`` when absent."""
        if not self.has(name):
            self.used.add(name)
            return None
        return (base / self.text(name)).resolve()

    def items(self) -> Iterator[tuple[str, object]]:
        self.used.update(self.data)
        return iter(self.data.items())

    def finish(self) -> None:
        """Raise on a key that was never read (a typo would otherwise be silently ignored)."""
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise ExperimentError(f"{self.source}: unknown key {self.key(unknown[0])}")
