"""Counterbalancing: the 8 alternating orders, balance, riddle rotation, ``laughlab orders``."""

from __future__ import annotations

import itertools
import json
import subprocess
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from experiment.config import StudyConfig
from experiment.design import CONDITIONS
from experiment.errors import ExperimentError
from experiment.orders import (
    ALTERNATING_ORDERS,
    balance,
    check_order,
    is_alternating,
    order_number_for,
    riddle_indices_for,
)
from experiment.plan import check_participant_id, make_plan


def test_the_eight_orders_are_all_the_alternating_permutations() -> None:
    alternating = {order for order in itertools.permutations(CONDITIONS) if is_alternating(order)}
    assert set(ALTERNATING_ORDERS) == alternating
    assert len(ALTERNATING_ORDERS) == 8
    assert ("SS", "LL", "SL", "LS") in ALTERNATING_ORDERS  # the paper's example


@pytest.mark.parametrize("participants", [8, 16, 24])
def test_eight_orders_balance_positions_transitions_and_first_role(participants: int) -> None:
    orders = [ALTERNATING_ORDERS[order_number_for(p, 8) - 1] for p in range(1, participants + 1)]
    report = balance(orders)
    k = participants // 8
    assert all(counts == (2 * k,) * 4 for counts in report.positions.values())
    assert len(report.transitions) == 8  # the 8 of 12 transitions alternation allows
    assert set(report.transitions.values()) == {3 * k}
    assert report.first_speaking == participants // 2
    assert report.problems() == []


def test_unbalanced_plans_are_reported() -> None:
    report = balance(ALTERNATING_ORDERS[:3])
    problems = report.problems()
    assert any("position" in p for p in problems)
    assert "3 of 3 participants start by speaking" in problems


def test_participant_to_order_scheme() -> None:
    assert [order_number_for(p, 8) for p in range(1, 11)] == [1, 2, 3, 4, 5, 6, 7, 8, 1, 2]
    with pytest.raises(ExperimentError, match=r"\(0\)"):
        order_number_for(0, 8)


def test_riddle_schemes() -> None:
    for p in range(1, 9):
        order = ALTERNATING_ORDERS[p - 1]
        assert sorted(riddle_indices_for(p, order, 4)) == [0, 1, 2, 3]
    assert riddle_indices_for(3, ALTERNATING_ORDERS[2], 4, scheme="fixed") == (0, 1, 2, 3)


@pytest.mark.parametrize("participants", [8, 16])
def test_riddles_balance_conditions_and_positions(french: StudyConfig, participants: int) -> None:
    trials = [
        trial for p in range(1, participants + 1) for trial in make_plan(french, f"p{p}", p).trials
    ]
    by_condition = Counter((trial.riddle.id, trial.condition) for trial in trials)
    by_position = Counter((trial.riddle.id, trial.position) for trial in trials)
    assert len(by_condition) == len(by_position) == 16
    assert set(by_condition.values()) == set(by_position.values()) == {participants // 4}


@given(st.permutations(list(CONDITIONS)))
def test_check_order_accepts_exactly_the_alternating_permutations(order: list[str]) -> None:
    if is_alternating(order):
        assert check_order(order) == tuple(order)
    else:
        with pytest.raises(ExperimentError, match="alternate"):
            check_order(order)
        assert check_order(order, allow_non_alternating=True) == tuple(order)


@pytest.mark.parametrize("participant", ["P07", "a-b_c", "x" * 32])
def test_valid_participant_ids(participant: str) -> None:
    assert check_participant_id(participant) == participant


@pytest.mark.parametrize("participant", ["", "x" * 33, "P 07", "P/07", "é", "P07;DROP"])
def test_bad_participant_ids(participant: str) -> None:
    with pytest.raises(ExperimentError, match="participant ID"):
        check_participant_id(participant)


Cli = Callable[..., subprocess.CompletedProcess[str]]


def test_orders_command_json_contract(cli: Cli) -> None:
    result = cli("orders", "--participants", "10", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    rows = data["participants"]
    assert rows[0] == {"participant": 1, "order": 1, "conditions": ["SS", "LS", "SL", "LL"]}
    assert [row["order"] for row in rows] == [1, 2, 3, 4, 5, 6, 7, 8, 1, 2]
    assert data["balance"]["problems"]  # 10 is not a multiple of 8


def test_orders_command_with_a_study(cli: Cli, studies: Path) -> None:
    result = cli("orders", "--config", studies / "riddles-en.toml", "--participants", "8", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["participants"][1]["riddles"] == ["scarecrow", "yawn", "skeletons", "bull"]
    assert data["balance"]["problems"] == []
    table = cli("orders")
    assert table.returncode == 0
    assert "balance: balanced" in table.stdout


def test_orders_command_bad_input(cli: Cli) -> None:
    result = cli("orders", "--participants", "0")
    assert result.returncode == 2
    assert result.stderr.strip() == "laughlab: error: --participants must be from 1 to 100000 (0)"
    missing = cli("orders", "--config", "absent.toml")
    assert missing.returncode == 2
    assert missing.stderr.startswith("laughlab: error: absent.toml: no such study configuration")
