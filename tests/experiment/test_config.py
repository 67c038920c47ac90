"""Study configuration: the shipped studies and clear errors on bad ones."""

# ruff: noqa: E501 -- the table of bad configurations reads best one case per line

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from experiment.config import StudyConfig, load_config
from experiment.design import ITEMS
from experiment.errors import ExperimentError
from experiment.orders import ALTERNATING_ORDERS


@pytest.mark.parametrize("name", ["french", "english"])
def test_shipped_studies_are_complete(name: str, request: pytest.FixtureRequest) -> None:
    config: StudyConfig = request.getfixturevalue(name)
    assert len(config.riddles) == 4
    assert len({r.id for r in config.riddles}) == 4
    assert [item.key for item in config.items] == list(ITEMS)
    for item in config.items:
        assert len(item.labels) == 5
    assert config.orders.orders == ALTERNATING_ORDERS
    assert config.agent.speaks_laugh.is_file()
    assert config.agent.listens_laugh.is_file()
    for riddle in config.riddles:
        assert len(riddle.card) == 2


def test_wording_depends_on_the_agents_role(french: StudyConfig, english: StudyConfig) -> None:
    amusing = {item.key: item for item in english.items}["amusing"]
    assert "amusing" in amusing.wording("speaks")
    assert "amused" in amusing.wording("listens")
    boring = {item.key: item for item in english.items}["boring"]
    assert "boring" in boring.wording("speaks")
    assert "bored" in boring.wording("listens")
    french_boring = {item.key: item for item in french.items}["boring"]
    assert "ennuyeux" in french_boring.speaks
    assert "s'ennuie" in french_boring.listens


def test_the_papers_riddle_is_in_the_french_study(french: StudyConfig) -> None:
    riddle = french.riddle("bailler")
    assert "je bâille" in riddle.question
    assert riddle.answer == "Je dors !"


@pytest.mark.parametrize(
    ("replace", "append", "expected"),
    [
        ({"end_silence_s = 0.45": "end_silence_s = -1"}, "", "listener.end_silence_s must be > 0 (-1)"),
        ({"vad_mode = 2": "vad_mode = 7"}, "", "listener.vad_mode must be from 0 to 3 (7)"),
        ({"frame_ms = 30": "frame_ms = 25"}, "", "listener.frame_ms must be 10, 20 or 30 (25)"),
        ({"rate = 150": 'rate = "fast"'}, "", "voice.rate must be an integer ('fast')"),
        ({"timeout_s = 60.0": "timeout_s = 60.0\nend_silense_s = 1"}, "", "unknown key listener.end_silense_s"),
        ({'name = "riddles-fr"\n': ""}, "", "study.name is missing"),
        ({}, "\n[orders.participants]\nP07 = 9\n", "order number must be from 1 to 8 (9)"),
        ({'\nriddles = "rotate"': '\nlist = [["SS", "SL", "LS", "LL"]]'}, "", "must alternate (SS, SL, LS, LL)"),
        ({'\nriddles = "rotate"': '\nlist = [["SS", "LS", "SL"]]'}, "", "exactly once (SS, LS, SL)"),
        ({'\nriddles = "rotate"': '\nlist = [["SS", "XX", "SL", "LL"]]'}, "", "unknown condition 'XX'"),
        ({'\nriddles = "rotate"': '\nriddles = "shuffle"'}, "", "orders.riddles must be one of rotate, fixed ('shuffle')"),
        ({'speaks_laugh = "': 'speaks_laugh = "missing-'}, "", "agent.speaks_laugh names no laugh request file"),
        ({'labels = ["Pas du tout", "Un peu", "Moyennement", "Plutôt", "Tout à fait"]': 'labels = ["1", "2"]'}, "", "must hold 5 strings, has 2"),
        ({'id = "jonathan"': 'id = "bailler"'}, "", "riddles ids must be unique ('bailler')"),
    ],
)  # fmt: skip
def test_bad_configuration_names_file_key_and_value(
    study_file: Callable[..., Path], replace: dict[str, str], append: str, expected: str
) -> None:
    path = study_file(replace=replace, append=append)
    with pytest.raises(ExperimentError) as caught:
        load_config(path)
    message = str(caught.value)
    assert message.startswith(str(path))
    assert expected in message


def test_too_few_riddles(study_file: Callable[..., Path]) -> None:
    text = study_file().read_text(encoding="utf-8")
    start = text.index('[[riddles]]\nid = "electricien"')
    path = study_file()
    path.write_text(text[:start] + text[text.index("[texts]") :], encoding="utf-8")
    with pytest.raises(ExperimentError, match=r"riddles must hold at least 4 riddles \(3\)"):
        load_config(path)


def test_custom_orders_and_assignment(study_file: Callable[..., Path]) -> None:
    path = study_file(
        replace={'\nriddles = "rotate"': '\nriddles = "fixed"\nlist = [["SS", "LL", "SL", "LS"]]'},
        append='\n[orders.participants]\nP07 = ["LL", "SL", "LS", "SS"]\nP08 = 1\n',
    )
    orders = load_config(path).orders
    assert orders.orders == (("SS", "LL", "SL", "LS"),)
    assert orders.assignment == {"P07": ("LL", "SL", "LS", "SS"), "P08": ("SS", "LL", "SL", "LS")}
    assert orders.riddles == "fixed"


def test_non_alternating_orders_when_allowed(study_file: Callable[..., Path]) -> None:
    path = study_file(
        replace={
            '\nriddles = "rotate"': '\nallow_non_alternating = true\nlist = [["SS", "SL", "LS", "LL"]]'
        }
    )
    assert load_config(path).orders.orders == (("SS", "SL", "LS", "LL"),)


def test_invalid_toml_and_missing_file(tmp_path: Path) -> None:
    broken = tmp_path / "broken.toml"
    broken.write_text("[study\nname = 1\n", encoding="utf-8")
    with pytest.raises(ExperimentError, match="not valid TOML"):
        load_config(broken)
    with pytest.raises(ExperimentError, match="no such study configuration"):
        load_config(tmp_path / "absent.toml")


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.text(max_size=200))
def test_any_text_is_a_study_or_one_clear_error(tmp_path: Path, text: str) -> None:
    path = tmp_path / "fuzz.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ExperimentError, match=r"fuzz\.toml: "):
        load_config(path)


TOML_VALUES = st.one_of(
    st.integers(-(2**63), 2**63 - 1).map(str),
    st.floats(allow_nan=True).map(repr),
    st.booleans().map(lambda v: str(v).lower()),
    st.text(alphabet="abc é1", max_size=5).map(lambda v: f'"{v}"'),
    st.lists(st.integers(-5, 5), max_size=3).map(str),
)


@settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    st.sampled_from(
        [
            "vad_mode = 2",
            "end_silence_s = 0.45",
            "riddle_pause_s = 0.7",
            "rate = 150",
            "smile_s = 2.5",
            "pitch = 55",
        ]
    ),
    TOML_VALUES,
)
def test_any_value_is_accepted_or_named_in_one_error(
    study_file: Callable[..., Path], line: str, value: str
) -> None:
    key = line.split(" = ", maxsplit=1)[0]
    path = study_file(replace={line: f"{key} = {value}"})
    message = load_error(path)
    if message is not None:
        assert message.startswith(str(path))
        assert key in message or "TOML" in message


def load_error(path: Path) -> str | None:
    """The message of the error loading ``path`` raises, None if it loads."""
    try:
        load_config(path)
    except ExperimentError as error:
        return str(error)
    return None
