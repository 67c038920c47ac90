"""How scripted participants answer the questionnaire: a documented model with condition effects.

For participant ``i``, condition ``c``, item ``k`` at position ``j`` (1–4) the latent rating is

    y = base[k] + effect[k][c] + u_i + v_ik − fatigue · (j − 1) + e,

with a participant offset ``u_i ~ N(0, participant_sd²)``, a participant-by-item offset
``v_ik ~ N(0, item_sd²)`` and noise ``e ~ N(0, noise_sd²)``; the answer is ``y`` rounded and
clipped to 1–5. The effects follow the direction of the paper's findings (Table 1): the agent
that laughs when it listens is rated warmer, more amused, less bored and less cold and to like
the riddle more than the agent that only smiles; the listening agent that only smiles is the
worst on those items; speaking, laughing raises mainly the agent's liking of its own riddle.
Funny, understood and spontaneous carry no condition effect. Response times are log-normal
around 2.5 s per item.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from experiment.design import ITEMS, RATING_MAX, RATING_MIN

BASE: dict[str, float] = {
    "funny": 3.0, "understood": 4.3, "agent_liking": 3.3, "spontaneous": 2.9, "warm": 3.0,
    "amusing": 3.0, "stiff": 2.9, "boring": 2.3, "cold": 2.4,
}  # fmt: skip
"""Mean rating of each item in the SS condition (the reference)."""

EFFECTS: dict[str, dict[str, float]] = {
    "funny": {"SS": 0.0, "SL": 0.0, "LS": 0.0, "LL": 0.0},
    "understood": {"SS": 0.0, "SL": 0.0, "LS": 0.0, "LL": 0.0},
    "agent_liking": {"SS": 0.0, "SL": 0.7, "LS": -0.8, "LL": 0.7},
    "spontaneous": {"SS": 0.0, "SL": 0.0, "LS": 0.0, "LL": 0.0},
    "warm": {"SS": 0.0, "SL": 0.3, "LS": -0.6, "LL": 0.5},
    "amusing": {"SS": 0.0, "SL": 0.3, "LS": -0.5, "LL": 0.6},
    "stiff": {"SS": 0.0, "SL": -0.1, "LS": 0.4, "LL": -0.1},
    "boring": {"SS": 0.0, "SL": -0.1, "LS": 0.8, "LL": -0.2},
    "cold": {"SS": 0.0, "SL": -0.1, "LS": 0.8, "LL": -0.1},
}
"""Shift of each item's mean rating per condition, relative to SS."""


@dataclass(frozen=True, slots=True)
class ResponseModel:
    """The model's spreads; ``effect_scale`` multiplies every condition effect (0 = none)."""

    participant_sd: float = 0.5
    item_sd: float = 0.4
    noise_sd: float = 0.7
    fatigue: float = 0.05
    effect_scale: float = 1.0
    rt_median_s: float = 2.5
    rt_sigma: float = 0.35


@dataclass(frozen=True, slots=True)
class Rater:
    """One scripted participant's answering habits, drawn once from the model."""

    model: ResponseModel
    offset: float
    item_offsets: dict[str, float] = field(default_factory=dict)

    @classmethod
    def draw(cls, model: ResponseModel, rng: np.random.Generator) -> Rater:
        offsets = {item: float(rng.normal(0.0, model.item_sd)) for item in ITEMS}
        return cls(model, float(rng.normal(0.0, model.participant_sd)), offsets)

    def rate(self, rng: np.random.Generator, *, item: str, condition: str, position: int) -> int:
        """One answer, 1–5."""
        model = self.model
        latent = (
            BASE[item]
            + model.effect_scale * EFFECTS[item][condition]
            + self.offset
            + self.item_offsets[item]
            - model.fatigue * (position - 1)
            + rng.normal(0.0, model.noise_sd)
        )
        return int(np.clip(np.rint(latent), RATING_MIN, RATING_MAX))

    def response_time(self, rng: np.random.Generator) -> float:
        """Seconds to answer one item."""
        return float(self.model.rt_median_s * np.exp(rng.normal(0.0, self.model.rt_sigma)))
