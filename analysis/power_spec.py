"""Where a power simulation's models come from: a pilot study, or effect sizes in a TOML file.

The effect-size file (docs/analysis.md, "Power"; an example is ``assets/power/paper-2014.toml``)::

    description = "what these numbers are and where they come from"   # optional
    sd = 1.0            # rating sd, every item and condition (optional, default 1.0)
    correlation = 0.5   # correlation of one participant's ratings in two conditions (default 0.5)

    [items.warm]
    means = { SS = 3.2, SL = 3.5, LS = 2.7, LL = 3.5 }   # required: all four conditions
    sd = 0.9                                             # optional: a number or a table per
    correlation = 0.4                                    #   condition; overrides the defaults

Each condition's ratings are then a normal rounded to 1–5 with that mean and sd
(:func:`analysis.power_model.moments_model`).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from analysis.design import CONDITIONS, ITEMS, RATING_MAX, RATING_MIN
from analysis.errors import AnalysisError
from analysis.load import SQLITE_MAGIC, read_responses
from analysis.power_model import RatingModel, moments_model, pilot_models

DEFAULT_SD = 1.0
DEFAULT_CORRELATION = 0.5
_TOP_KEYS = {"description", "sd", "correlation", "items"}
_ITEM_KEYS = {"means", "sd", "correlation"}


def read_pilot(path: str | Path) -> dict[str, RatingModel]:
    """The models of a pilot: a ``.toml`` of effect sizes, else a tidy CSV or study database."""
    path = Path(path)
    if path.suffix.lower() == ".toml" and not _is_sqlite(path):
        return read_effect_sizes(path)
    return pilot_models(read_responses(path))


def _is_sqlite(path: Path) -> bool:
    try:
        with path.open("rb") as stream:
            return stream.read(len(SQLITE_MAGIC)) == SQLITE_MAGIC
    except OSError:
        return False


def read_effect_sizes(path: str | Path) -> dict[str, RatingModel]:
    """One model per item of an effect-size TOML file (format in the module docstring).

    Raises
    ------
    AnalysisError
        The file is missing or not TOML, or a key or value is wrong; the message names the
        file, the key and the value.
    """
    path = Path(path)
    if not path.is_file():
        raise AnalysisError(f"{path}: no such file")
    try:
        document = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise AnalysisError(f"{path}: not a readable TOML file ({error})") from None
    try:
        return parse_effect_sizes(document)
    except AnalysisError as error:
        raise AnalysisError(f"{path}: {error}") from None


def parse_effect_sizes(document: dict[str, Any]) -> dict[str, RatingModel]:
    """The models of an effect-size document already parsed from TOML."""
    _known_keys(document, _TOP_KEYS, "")
    if "description" in document and not isinstance(document["description"], str):
        raise AnalysisError(f"description={document['description']!r} must be a string")
    sd = _per_condition(document.get("sd", DEFAULT_SD), "sd")
    correlation = _correlation(document.get("correlation", DEFAULT_CORRELATION), "correlation")
    items = document.get("items")
    if not isinstance(items, dict) or not items:
        raise AnalysisError("no [items.NAME] table: give at least one item's means")
    models = {}
    for item in items:
        if item not in ITEMS:
            raise AnalysisError(f"[items.{item}]: {item!r} is not one of {', '.join(ITEMS)}")
    for item in (name for name in ITEMS if name in items):
        where = f"items.{item}"
        table = items[item]
        if not isinstance(table, dict):
            raise AnalysisError(f"{where}={table!r} must be a table")
        _known_keys(table, _ITEM_KEYS, f"{where}.")
        if "means" not in table:
            raise AnalysisError(f"[{where}] has no means")
        means = _per_condition(table["means"], f"{where}.means", require_table=True)
        for condition, mean in means.items():
            if not RATING_MIN < mean < RATING_MAX:
                raise AnalysisError(
                    f"{where}.means.{condition}={mean:g} must be between {RATING_MIN} and "
                    f"{RATING_MAX} (exclusive)"
                )
        item_sd = _per_condition(table["sd"], f"{where}.sd") if "sd" in table else sd
        item_correlation = (
            _correlation(table["correlation"], f"{where}.correlation")
            if "correlation" in table
            else correlation
        )
        try:
            models[item] = moments_model(item, means, item_sd, item_correlation)
        except AnalysisError as error:
            raise AnalysisError(f"[{where}] {error}") from None
    return models


def _known_keys(table: dict[str, Any], allowed: set[str], prefix: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise AnalysisError(
            f"unknown key {prefix}{unknown[0]} (allowed: {', '.join(sorted(allowed))})"
        )


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise AnalysisError(f"{where}={value!r} must be a number")
    return float(value)


def _per_condition(value: object, where: str, *, require_table: bool = False) -> dict[str, float]:
    """A number for every condition, or a table ``{SS = .., SL = .., LS = .., LL = ..}``."""
    if isinstance(value, dict):
        _known_keys(value, set(CONDITIONS), f"{where}.")
        absent = [c for c in CONDITIONS if c not in value]
        if absent:
            raise AnalysisError(f"{where} has no {', '.join(absent)}")
        values = {c: _number(value[c], f"{where}.{c}") for c in CONDITIONS}
    elif require_table:
        raise AnalysisError(
            f"{where}={value!r} must be a table {{SS = .., SL = .., LS = .., LL = ..}}"
        )
    else:
        values = dict.fromkeys(CONDITIONS, _number(value, where))
    if where.endswith("sd"):
        bad = next((c for c, v in values.items() if not v > 0), None)
        if bad is not None:
            named = f"{where}.{bad}" if isinstance(value, dict) else where
            raise AnalysisError(f"{named}={values[bad]:g} must be > 0")
    return values


def _correlation(value: object, where: str) -> float:
    # four conditions with one common correlation are a valid correlation matrix from −1/3 up
    number = _number(value, where)
    if not -1.0 / 3.0 < number < 1.0:
        raise AnalysisError(f"{where}={number:g} must be in (-1/3, 1)")
    return number
