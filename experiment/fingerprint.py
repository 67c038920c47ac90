"""The study's design as stored in its database: what must not change while participants run.

A study database records the design it was started under: the riddles (ids, texts, the lines
the participant reads, and the content of their recordings and label files), the condition
orders and their assignment, and the questionnaire items (keys, wordings, labels). Answers
collected under two designs cannot be compared, so a session under a changed design is refused
and the message says what changed (:func:`design_changes`). Texts of the screens, timings,
voices and devices are not part of the design: they may be tuned during a study.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from experiment.config import StudyConfig
from experiment.digests import file_sha256


def _digest(path: Path | None) -> str | None:
    """The SHA-256 of a file's content (None for no file; the path itself does not count)."""
    return None if path is None else file_sha256(path)


def design_of(config: StudyConfig) -> dict[str, Any]:
    """Everything of ``config`` that defines the design, as plain JSON values."""
    orders = config.orders
    return {
        "riddles": [
            {
                "id": riddle.id,
                "question": riddle.question,
                "answer": riddle.answer,
                "card": list(riddle.card),
                "question_audio": _digest(riddle.question_audio),
                "answer_audio": _digest(riddle.answer_audio),
                "question_labels": _digest(riddle.question_labels),
                "answer_labels": _digest(riddle.answer_labels),
            }
            for riddle in config.riddles
        ],
        "orders": {
            "list": [list(order) for order in orders.orders],
            "participants": {name: list(order) for name, order in orders.assignment.items()},
            "allow_non_alternating": orders.allow_non_alternating,
            "riddles": orders.riddles,
        },
        "items": [
            {
                "key": item.key,
                "speaks": item.speaks,
                "listens": item.listens,
                "labels": list(item.labels),
            }
            for item in config.items
        ],
    }


def design_json(config: StudyConfig) -> str:
    """:func:`design_of` as canonical JSON (the text stored in the database)."""
    return json.dumps(design_of(config), sort_keys=True, ensure_ascii=False, separators=(",", ":"))


def design_changes(stored: str, config: StudyConfig) -> list[str]:
    """What differs between a stored design and ``config``'s, in words (empty: the same)."""
    try:
        old = json.loads(stored)
        old_riddles = {r["id"]: r for r in old["riddles"]}
        old_orders, old_items = old["orders"], {i["key"]: i for i in old["items"]}
    except (ValueError, KeyError, TypeError):
        return ["the stored design is unreadable"]
    new = design_of(config)
    new_riddles = {r["id"]: r for r in new["riddles"]}
    changes = [f"riddle {key!r} removed" for key in old_riddles if key not in new_riddles]
    changes += [f"riddle {key!r} added" for key in new_riddles if key not in old_riddles]
    for key, riddle in new_riddles.items():
        if key in old_riddles:
            fields = [name for name, value in riddle.items() if old_riddles[key].get(name) != value]
            changes += [f"riddle {key!r} {name.replace('_', ' ')} changed" for name in fields]
    if not changes and list(old_riddles) != list(new_riddles):
        changes.append("riddles reordered")
    for name, value in new["orders"].items():
        if old_orders.get(name) != value:
            changes.append(f"orders.{name} changed")
    for item in new["items"]:
        before = old_items.get(item["key"])
        if before is None:
            changes.append(f"questionnaire item {item['key']!r} added")
        elif before != item:
            changes.append(f"questionnaire item {item['key']!r} changed")
    return changes
