"""A participant's plan: which condition and riddle at each of the four positions."""

from __future__ import annotations

from dataclasses import dataclass

from experiment.config import Riddle, StudyConfig
from experiment.design import Condition, Expression, Role, expression_of, role_of
from experiment.ids import PARTICIPANT_ID, check_participant_id, shown
from experiment.orders import order_number_for, riddle_indices_for

__all__ = [
    "PARTICIPANT_ID",
    "Plan",
    "Trial",
    "check_participant_id",
    "make_plan",
    "shown",
]


@dataclass(frozen=True, slots=True)
class Trial:
    """One of a participant's four trials."""

    position: int
    condition: Condition
    riddle: Riddle

    @property
    def role(self) -> Role:
        return role_of(self.condition)

    @property
    def expression(self) -> Expression:
        return expression_of(self.condition)


@dataclass(frozen=True, slots=True)
class Plan:
    """A participant's session: their number, order (0 = assigned by hand) and trials."""

    participant: str
    number: int
    order: int
    trials: tuple[Trial, ...]

    @property
    def conditions(self) -> tuple[Condition, ...]:
        return tuple(trial.condition for trial in self.trials)


def make_plan(config: StudyConfig, participant: str, number: int) -> Plan:
    """The plan of participant ``participant``, the ``number``-th of the study (1-based).

    An assignment in the configuration (``[orders.participants]``) wins; otherwise participant
    number ``p`` gets order ``((p - 1) mod n) + 1`` of the configured list. Riddles follow
    :func:`~experiment.orders.riddle_indices_for` (or the configured order with
    ``orders.riddles = "fixed"``).
    """
    check_participant_id(participant)
    orders = config.orders
    if participant in orders.assignment:
        conditions = orders.assignment[participant]
        matching = [i + 1 for i, order in enumerate(orders.orders) if order == conditions]
        order = matching[0] if matching else 0
    else:
        order = order_number_for(number, len(orders.orders))
        conditions = orders.orders[order - 1]
    riddles = riddle_indices_for(number, conditions, len(config.riddles), scheme=orders.riddles)
    trials = tuple(
        Trial(position, condition, config.riddles[riddles[position - 1]])
        for position, condition in enumerate(conditions, start=1)
    )
    return Plan(participant, number, order, trials)
