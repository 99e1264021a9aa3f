"""Semantic checks: names, duplicates, rule effects, restoration cycles, stages, agent blocks."""

from __future__ import annotations

import pytest

from cogarch.agents import parameter_models
from cogarch.errors import Problem, ScenarioError
from cogarch.scenario import parse_scenario
from cogarch.scenario.checks import check_scenario, describe_error, known_list

#: A valid two-level chain in flow style, one rule per line (rules[i] is on line 12 + i).
BASE = """\
format: 1
name: chain
steps: 1000
sensors: [Food, Grocery]
motors: [Eat, Buy]
pains:
  hunger: {rate: 0.01}
resources:
  food: {tau: 4}
  money: {tau: 4}
rules:
  - {sensor: Food, motor: Eat, relieves: hunger, consumes: food}
  - {sensor: Grocery, motor: Buy, restores: food, consumes: money}
"""


def problems_of(text: str) -> list[Problem]:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="s.yaml", agent_models=parameter_models)
    return info.value.problems


def only_problem(text: str) -> Problem:
    found = problems_of(text)
    assert len(found) == 1, [str(p) for p in found]
    return found[0]


def edit(old: str, new: str, text: str = BASE) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def test_base_is_valid() -> None:
    s = parse_scenario(BASE)
    assert check_scenario(s) == []


def test_unknown_resource_in_a_rule() -> None:
    p = only_problem(edit("restores: food, consumes: money", "restores: food, consumes: mony"))
    assert (p.line, p.column, p.field) == (13, 61, "rules[1].consumes")
    assert p.reason == "unknown resource 'mony' (did you mean 'money'? known: food, money)"
    assert str(p) == ("s.yaml:13:61: rules[1].consumes: unknown resource 'mony' "
                      "(did you mean 'money'? known: food, money)")


@pytest.mark.parametrize(
    ("old", "new", "field", "kind"),
    [
        ("{sensor: Food, motor: Eat,", "{sensor: Fod, motor: Eat,", "rules[0].sensor", "sensor"),
        ("{sensor: Food, motor: Eat,", "{sensor: Food, motor: Et,", "rules[0].motor", "motor"),
        ("relieves: hunger", "relieves: hungr", "rules[0].relieves", "pain"),
        ("restores: food", "restores: fod", "rules[1].restores", "resource"),
    ],
)
def test_unknown_names_in_rules(old: str, new: str, field: str, kind: str) -> None:
    p = only_problem(edit(old, new))
    assert p.field == field and p.line == 12 + int(field[6])
    assert p.reason.startswith(f"unknown {kind} ")


def test_duplicate_rule_pair() -> None:
    text = BASE + "  - {sensor: Food, motor: Eat, relieves: hunger}\n"
    p = only_problem(text)
    assert (p.line, p.column, p.field) == (14, 5, "rules[2]")
    assert p.reason == "duplicate rule for (Food, Eat) (first: rules[0])"


def test_rule_without_effect() -> None:
    p = only_problem(BASE + "  - {sensor: Food, motor: Buy}\n")
    assert (p.line, p.column, p.field) == (14, 5, "rules[2]")
    assert "rule has no effect" in p.reason


def test_amount_without_relieves_or_restores() -> None:
    p = only_problem(BASE + "  - {sensor: Food, motor: Buy, consumes: food, amount: 2}\n")
    assert (p.line, p.field) == (14, "rules[2].amount")
    assert "amount needs relieves or restores" in p.reason


def test_rule_restores_and_consumes_the_same_resource() -> None:
    p = only_problem(BASE + "  - {sensor: Food, motor: Buy, restores: money, consumes: money}\n")
    assert (p.line, p.column, p.field) == (14, 59, "rules[2].consumes")
    assert "restores and consumes the same resource 'money'" in p.reason


def test_restoration_cycle() -> None:
    text = edit("sensors: [Food, Grocery]", "sensors: [Food, Grocery, Bank]")
    text = edit("motors: [Eat, Buy]", "motors: [Eat, Buy, Withdraw]", text)
    text += "  - {sensor: Bank, motor: Withdraw, restores: money, consumes: food}\n"
    p = only_problem(text)
    assert (p.line, p.column, p.field) == (14, 5, "rules[2]")
    assert p.reason == "restoration cycle food -> money -> food"


def test_longer_restoration_cycle_is_named_once() -> None:
    text = edit("sensors: [Food, Grocery]", "sensors: [Food, Grocery, A, B]")
    text = edit("motors: [Eat, Buy]", "motors: [Eat, Buy, X]", text)
    text = edit("money: {tau: 4}", "money: {tau: 4}\n  limit: {tau: 4}", text)
    text += (
        "  - {sensor: A, motor: X, restores: money, consumes: limit}\n"
        "  - {sensor: B, motor: X, restores: limit, consumes: food}\n"
    )
    found = problems_of(text)
    assert [p.reason for p in found] == ["restoration cycle food -> money -> limit -> food"]
    assert found[0].field == "rules[3]"


def test_alternatives_and_shared_consumption_are_not_cycles() -> None:
    text = edit("sensors: [Food, Grocery]", "sensors: [Food, Grocery, Market]")
    text += (
        "  - {sensor: Market, motor: Buy, restores: food, consumes: money}\n"
        "  - {sensor: Market, motor: Eat, relieves: hunger, consumes: food}\n"
    )
    assert parse_scenario(text).rules[2].sensor == "Market"


def test_duplicate_sensor_name() -> None:
    p = only_problem(edit("sensors: [Food, Grocery]", "sensors: [Food, Grocery, Food]"))
    assert (p.line, p.column, p.field) == (4, 26, "sensors[2]")
    assert p.reason == "duplicate name 'Food' (first: sensors[0])"


def test_sensor_motor_clash() -> None:
    p = only_problem(edit("motors: [Eat, Buy]", "motors: [Eat, Buy, Grocery]"))
    assert (p.line, p.column, p.field) == (5, 20, "motors[2]")
    assert p.reason == "'Grocery' is both a sensor and a motor"


STAGED = BASE + "environment:\n  mode: graded\n  stages:\n"


def test_valid_stages_and_stages_in_normal_mode() -> None:
    s = parse_scenario(STAGED + "    - {at: 0, add: [Food]}\n    - {at: 10, add: [Grocery, Buy]}\n")
    assert s.environment.stages is not None and len(s.environment.stages) == 2
    normal = edit("mode: graded", "mode: normal", STAGED) + "    - {at: 0, add: [Food, Grocery]}\n"
    assert parse_scenario(normal).environment.mode == "normal"


def test_sensor_in_two_stages() -> None:
    p = only_problem(STAGED + "    - {at: 0, add: [Food]}\n    - {at: 10, add: [Grocery, Food]}\n")
    assert (p.line, p.column, p.field) == (18, 31, "environment.stages[1].add[1]")
    assert p.reason == "sensor 'Food' is already added in stages[0]"


def test_stages_out_of_order() -> None:
    p = only_problem(STAGED + "    - {at: 0, add: [Food]}\n    - {at: 0, add: [Grocery]}\n")
    assert (p.line, p.column, p.field) == (18, 12, "environment.stages[1].at")
    assert "strictly increasing" in p.reason


def test_first_stage_must_be_at_zero() -> None:
    p = only_problem(STAGED + "    - {at: 5, add: [Food]}\n")
    assert (p.line, p.column, p.field) == (17, 12, "environment.stages[0].at")
    assert p.reason == "the first stage must be at step 0, got 5"


def test_unknown_name_in_a_stage() -> None:
    p = only_problem(STAGED + "    - {at: 0, add: [Food, Bnak]}\n")
    assert (p.line, p.column, p.field) == (17, 27, "environment.stages[0].add[1]")
    assert p.reason.startswith("unknown sensor or motor 'Bnak' (known: Buy, Eat, Food, Grocery)")


def test_unknown_agent_points_at_its_key() -> None:
    p = only_problem(BASE + "agents:\n  random: {}\n  orcale: {scarce: 0.3}\n")
    assert (p.line, p.column, p.field) == (16, 3, "agents.orcale")
    assert p.reason.startswith("unknown agent 'orcale' (did you mean 'oracle'? known: ")
    assert "oracle" in p.reason and "random" in p.reason


def test_agent_parameters_are_validated() -> None:
    found = problems_of(BASE + "agents:\n  oracle: {scarce: 1.5, depth: 3}\n  random: {x: 1}\n")
    assert [(p.line, p.column, p.field) for p in found] == [
        (15, 20, "agents.oracle.scarce"),
        (15, 25, "agents.oracle.depth"),
        (16, 12, "agents.random.x"),
    ]
    assert found[0].reason == "must be <= 1, got 1.5"
    assert found[1].reason == "unknown key 'depth' (known: scarce)"
    assert found[2].reason.startswith("unknown key 'x'")


def test_agent_blocks_are_checked_only_against_the_models_given() -> None:
    text = BASE + "agents:\n  oracle: {scarce: 1.5}\n  nobody: {}\n"
    assert parse_scenario(text).agents["nobody"] == {}  # the format alone knows no agents
    models = {"oracle": parameter_models()["oracle"]}
    found = problems_of(text)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="s.yaml", agent_models=lambda: models)
    assert [p.field for p in info.value.problems] == [p.field for p in found] == [
        "agents.oracle.scarce",
        "agents.nobody",
    ]
    assert "known: oracle)" in info.value.problems[1].reason


def test_agent_parameter_zero_is_out_of_range() -> None:
    p = only_problem(BASE + "agents:\n  oracle:\n    scarce: 0\n")
    assert (p.line, p.column, p.field) == (16, 13, "agents.oracle.scarce")
    assert p.reason == "must be > 0, got 0"


def test_every_semantic_problem_is_reported() -> None:
    text = edit("motors: [Eat, Buy]", "motors: [Eat, Buy, Food]")
    text = edit("consumes: money", "consumes: cash", text)
    text += "  - {sensor: Food, motor: Eat, relieves: hunger}\nagents: {nobody: {}}\n"
    found = problems_of(text)
    assert [p.field for p in found] == [
        "motors[2]",
        "rules[1].consumes",
        "rules[2]",
        "agents.nobody",
    ]


def test_helpers() -> None:
    assert known_list([]) == "none"
    assert known_list(f"n{i:02}" for i in range(12)).endswith("n09, ... and 2 more")
    err = {"type": "float_type", "input": None, "loc": ("x",), "msg": "m"}
    assert describe_error(err) == "expected a number, got null"
