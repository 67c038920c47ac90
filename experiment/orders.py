"""Counterbalanced condition orders: the 8 alternating orders, assignment and balance reports.

Speaking and listening alternate in every order (the paper's example: SS, LL, SL, LS). Of the 24
orders of the four conditions, 8 alternate; with all 8, participant ``p`` gets order
``((p - 1) mod 8) + 1``, so each condition appears twice in each position, each possible
transition three times, and half the participants start by speaking.

Riddles are counterbalanced too (:func:`riddle_indices_for`): in every 8 participants each
riddle meets each condition twice and each position twice.
"""

from __future__ import annotations

import itertools
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

from experiment.design import CONDITIONS, Condition, role_of
from experiment.errors import ExperimentError

ALTERNATING_ORDERS: tuple[tuple[Condition, ...], ...] = (
    ("SS", "LS", "SL", "LL"),
    ("SS", "LL", "SL", "LS"),
    ("SL", "LS", "SS", "LL"),
    ("SL", "LL", "SS", "LS"),
    ("LS", "SS", "LL", "SL"),
    ("LS", "SL", "LL", "SS"),
    ("LL", "SS", "LS", "SL"),
    ("LL", "SL", "LS", "SS"),
)
"""The 8 orders in which the agent's role alternates, numbered 1..8 in this order."""


def is_alternating(order: Sequence[str]) -> bool:
    """Whether consecutive conditions of ``order`` always change the agent's role."""
    return all(role_of(a) != role_of(b) for a, b in itertools.pairwise(order))


def check_order(
    order: Sequence[object], *, allow_non_alternating: bool = False, where: str = "order"
) -> tuple[Condition, ...]:
    """Validate one order: every condition exactly once, roles alternating unless allowed.

    Parameters
    ----------
    order : sequence of str
        Four condition codes.
    allow_non_alternating : bool
        Accept orders in which the agent speaks (or listens) twice in a row.
    where : str
        Names the order in error messages (``study.toml: orders.list[3]``).

    Returns
    -------
    tuple of str
        The order as condition codes.

    Raises
    ------
    ExperimentError
        An unknown or repeated condition, a missing one, or roles that do not alternate.
    """
    codes: list[Condition] = []
    for code in order:
        text = code.upper() if isinstance(code, str) else code
        if text not in CONDITIONS:
            raise ExperimentError(f"{where}: unknown condition {code!r} (use SS, SL, LS, LL)")
        codes.append(text)
    shown = ", ".join(codes)
    if sorted(codes) != sorted(CONDITIONS):
        raise ExperimentError(f"{where}: must hold each of SS, SL, LS, LL exactly once ({shown})")
    if not allow_non_alternating and not is_alternating(codes):
        raise ExperimentError(
            f"{where}: speaking and listening must alternate ({shown});"
            " set orders.allow_non_alternating = true to allow it"
        )
    return tuple(codes)


def order_number_for(participant: int, n_orders: int) -> int:
    """The order (1-based) of participant number ``participant``: ``((p - 1) mod n) + 1``."""
    if participant < 1:
        raise ExperimentError(f"participant number must be >= 1 ({participant})")
    return (participant - 1) % n_orders + 1


RIDDLE_SHIFTS = (0, 1, 2, 3, 1, 0, 3, 2)
"""Riddle shift of participants 1..8 (then again): with the 8 orders, each riddle meets each
condition twice and each position twice in every 8 participants (found by exhaustive search)."""


def riddle_indices_for(
    participant: int, conditions: Sequence[str], n_riddles: int, *, scheme: str = "rotate"
) -> tuple[int, ...]:
    """Which riddle (0-based index) each position of participant ``participant`` gets.

    ``rotate`` ties riddles to conditions through a shift that changes with the participant:
    condition ``c`` gets riddle ``(index(c) + shift) mod R`` with the shift of
    :data:`RIDDLE_SHIFTS`, so riddles are balanced over conditions and positions in every 8
    participants of the default orders. ``fixed`` tells the riddles in the configured order.
    """
    if scheme == "fixed":
        return tuple(position % n_riddles for position in range(len(conditions)))
    shift = RIDDLE_SHIFTS[(participant - 1) % len(RIDDLE_SHIFTS)]
    return tuple((CONDITIONS.index(code) + shift) % n_riddles for code in conditions)


@dataclass(frozen=True, slots=True)
class Balance:
    """How a planned set of orders balances positions, transitions and the first role.

    Attributes
    ----------
    participants : int
        How many participants were planned.
    positions : dict of str to tuple of int
        For each condition, how many participants have it at positions 1..4.
    transitions : dict of str to int
        Count of each ``"A>B"`` transition (condition A directly followed by B).
    first_speaking : int
        Participants whose first trial has the agent speak.
    """

    participants: int
    positions: dict[str, tuple[int, ...]]
    transitions: dict[str, int]
    first_speaking: int

    @property
    def positions_balanced(self) -> bool:
        """Every condition equally often at every position."""
        counts = {count for row in self.positions.values() for count in row}
        return len(counts) == 1

    @property
    def transitions_balanced(self) -> bool:
        """Every transition that occurs occurs equally often."""
        return len(set(self.transitions.values())) <= 1

    def problems(self) -> list[str]:
        """Plain-language notes on what is unbalanced (empty when all is balanced)."""
        notes = []
        if not self.positions_balanced:
            notes.append("conditions are not equally often at each position")
        if not self.transitions_balanced:
            notes.append("transitions between conditions do not occur equally often")
        if 2 * self.first_speaking != self.participants:
            notes.append(
                f"{self.first_speaking} of {self.participants} participants start by speaking"
            )
        return notes


def balance(orders: Sequence[Sequence[str]]) -> Balance:
    """Count positions, transitions and first roles over one order per participant."""
    positions: dict[str, list[int]] = {code: [0] * len(CONDITIONS) for code in CONDITIONS}
    transitions: Counter[str] = Counter()
    for order in orders:
        for index, code in enumerate(order):
            positions[code][index] += 1
        transitions.update(f"{a}>{b}" for a, b in itertools.pairwise(order))
    return Balance(
        participants=len(orders),
        positions={code: tuple(row) for code, row in positions.items()},
        transitions=dict(sorted(transitions.items())),
        first_speaking=sum(1 for order in orders if role_of(order[0]) == "speaks"),
    )
