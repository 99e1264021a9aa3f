"""The safe YAML loader: decoding, YAML syntax, refused constructs, shape errors with positions."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cogarch.errors import Problem, ScenarioError
from cogarch.scenario import Scenario, load_scenario, parse_scenario
from tests.cli_helpers import cli

#: The 6-level example of the reference (section 3), with registered agents.
PAPER_6 = """\
format: 1
name: paper-6
description: Table I of the paper, six levels.
seed: 1
steps: 20000
sensors: [Food, Grocery, Bank, Office, School, Sandbox]
motors:  [Eat, Buy, Withdraw, Work, Study, Play]
pains:
  hunger: {rate: 0.01, threshold: 0.2}
resources:
  food:  {tau: 4}
  money: {tau: 4}
  limit: {tau: 4}
  job:   {tau: 4}
  mood:  {tau: 4}
rules:
  - {sensor: Food,    motor: Eat,      relieves: hunger, consumes: food}
  - {sensor: Grocery, motor: Buy,      restores: food,   consumes: money}
  - {sensor: Bank,    motor: Withdraw, restores: money,  consumes: limit}
  - {sensor: Office,  motor: Work,     restores: limit,  consumes: job}
  - {sensor: School,  motor: Study,    restores: job,    consumes: mood}
  - {sensor: Sandbox, motor: Play,     restores: mood}
environment:
  mode: graded            # or normal
  stages:                 # graded only
    - {at: 0,   add: [Food, Grocery]}
    - {at: 500, add: [Bank]}
agents:
  oracle: {scarce: 0.4}
  random: {}
"""

#: A small valid scenario in block style; tests replace one line to break it.
SMALL = """\
format: 1
name: small
steps: 100
sensors: [Food]
motors: [Eat]
pains:
  hunger:
    rate: 0.01
resources:
  food:
    tau: 4
rules:
  - sensor: Food
    motor: Eat
    relieves: hunger
    consumes: food
"""


def problems_of(text: str | bytes, source: str = "s.yaml") -> list[Problem]:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source=source)
    assert info.value.problems, "a ScenarioError must list at least one problem"
    return info.value.problems


def only_problem(text: str | bytes) -> Problem:
    found = problems_of(text)
    assert len(found) == 1, [str(p) for p in found]
    return found[0]


def replace_line(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


# --- valid input ------------------------------------------------------------------------------


def test_paper_6_loads_and_keeps_its_values() -> None:
    s = parse_scenario(PAPER_6)
    assert isinstance(s, Scenario)
    assert (s.format, s.name, s.seed, s.steps) == (1, "paper-6", 1, 20000)
    assert s.description == "Table I of the paper, six levels."
    assert s.sensors == ["Food", "Grocery", "Bank", "Office", "School", "Sandbox"]
    assert s.motors == ["Eat", "Buy", "Withdraw", "Work", "Study", "Play"]
    assert s.pains["hunger"].rate == 0.01 and s.pains["hunger"].threshold == 0.2
    assert s.pains["hunger"].max == 1.0
    assert set(s.resources) == {"food", "money", "limit", "job", "mood"}
    assert all(r.tau == 4.0 for r in s.resources.values())
    assert [(r.sensor, r.motor, r.restores, r.consumes) for r in s.rules][1] == (
        "Grocery",
        "Buy",
        "food",
        "money",
    )
    assert s.rules[0].relieves == "hunger" and s.rules[5].consumes is None
    assert s.environment.mode == "graded"
    assert s.environment.stages is not None
    assert [(st.at, st.add) for st in s.environment.stages] == [
        (0, ["Food", "Grocery"]),
        (500, ["Bank"]),
    ]
    assert s.agents == {"oracle": {"scarce": 0.4}, "random": {}}
    # Round trip: dumping and re-validating gives the same scenario.
    assert Scenario.model_validate(s.model_dump()) == s


def test_bytes_and_file_load_the_same(tmp_path: Path) -> None:
    path = tmp_path / "paper.yaml"
    path.write_bytes(b"\xef\xbb\xbf" + PAPER_6.encode())  # a UTF-8 BOM is fine
    assert load_scenario(path) == parse_scenario(PAPER_6.encode()) == parse_scenario(PAPER_6)


def test_yaml_1_2_scalars_yes_no_and_exponents() -> None:
    text = SMALL.replace("[Food]", "[No]").replace("sensor: Food", "sensor: No")
    text = text.replace("rate: 0.01", "rate: 1e-2")
    s = parse_scenario(text)
    assert s.sensors == ["No"] and s.pains["hunger"].rate == 0.01


def test_an_integer_is_fine_where_a_float_is_expected() -> None:
    s = parse_scenario(replace_line(SMALL, "rate: 0.01", "rate: 0"))
    assert s.pains["hunger"].rate == 0.0


# --- decoding and YAML level ------------------------------------------------------------------


def test_non_utf8_byte_is_reported_at_its_position() -> None:
    data = SMALL.replace("name: small", "name: sm\xe4ll").encode("latin-1")
    p = only_problem(data)
    assert (p.file, p.line, p.column, p.field) == ("s.yaml", 2, 9, "")
    assert "not UTF-8" in p.reason and "0xe4" in p.reason


def test_yaml_syntax_error_uses_the_problem_mark() -> None:
    p = only_problem("format: 1\nname: [a, b\nsteps: 3\n")
    assert p.line == 3 and p.column == 6
    assert p.reason.startswith("YAML syntax error")
    assert str(p).startswith("s.yaml:3:6: YAML syntax error")


@pytest.mark.parametrize("text", ["", "\n\n", "# only a comment\n  # another\n"])
def test_empty_file(text: str) -> None:
    p = only_problem(text)
    assert p.reason == "empty scenario" and p.field == ""


@pytest.mark.parametrize(
    ("text", "kind", "line", "col"),
    [("- a\n- b\n", "a list", 1, 1), ("\n  just text\n", "a single value", 2, 3)],
)
def test_top_level_must_be_a_mapping(text: str, kind: str, line: int, col: int) -> None:
    p = only_problem(text)
    assert (p.line, p.column) == (line, col)
    assert "top level must be a mapping" in p.reason and kind in p.reason


def test_several_documents() -> None:
    p = only_problem(SMALL + "---\nformat: 1\n")
    assert p.line == 17 and p.column == 1
    assert "more than one YAML document" in p.reason


def test_duplicate_key_points_at_the_second_key() -> None:
    text = replace_line(SMALL, "    tau: 4\n", "    tau: 4\n    tau: 5\n")
    p = only_problem(text)
    assert (p.line, p.column, p.field) == (12, 5, "resources.food.tau")
    assert p.reason == "duplicate key 'tau' (first at line 11)"


def test_python_tag_is_refused_and_nothing_runs(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    text = replace_line(
        SMALL, "steps: 100", f'steps: !!python/object/apply:os.system ["touch {marker}"]'
    )
    p = only_problem(text)
    assert (p.line, p.column, p.field) == (3, 8, "steps")
    assert "tag '!!python/object/apply:os.system' is not allowed" in p.reason
    assert not marker.exists()


@pytest.mark.parametrize("tag", ["!!binary", "!!timestamp", "!local", "!!set"])
def test_other_non_core_tags_are_refused(tag: str) -> None:
    p = only_problem(replace_line(SMALL, "name: small", f"name: {tag} small"))
    assert (p.line, p.column, p.field) == (2, 7, "name")
    assert "is not allowed" in p.reason


def test_aliases_are_refused() -> None:
    text = replace_line(SMALL, "sensors: [Food]", "sensors: &names [Food]")
    text = replace_line(text, "motors: [Eat]", "motors: *names")
    p = only_problem(text)
    assert (p.line, p.column) == (5, 9)
    assert "aliases (*names) are not allowed" in p.reason


def test_non_string_key() -> None:
    p = only_problem(replace_line(SMALL, "    tau: 4", "    tau: 4\n    7: 1"))
    assert (p.line, p.column, p.field) == (12, 5, "resources.food.7")
    assert "keys must be plain strings" in p.reason


def test_too_deep_nesting_is_a_problem_not_a_crash() -> None:
    deep = "agents:\n  random: " + "[" * 200 + "]" * 200 + "\n"
    found = problems_of(SMALL + deep)
    assert any("nested more than" in p.reason for p in found)
    very_deep = "agents: " + "[" * 100_000 + "]" * 100_000 + "\n"
    assert problems_of(SMALL + very_deep)


# --- shape validation -------------------------------------------------------------------------


def test_unknown_key_points_at_the_key() -> None:
    found = problems_of(replace_line(SMALL, "    tau: 4", "    tua: 4"))
    by_field = {p.field: p for p in found}
    p = by_field["resources.food.tua"]
    assert (p.line, p.column) == (11, 5)
    assert p.reason.startswith("unknown key 'tua'") and "known: initial_used, tau" in p.reason
    missing = by_field["resources.food"]  # the missing `tau` points at the mapping
    assert (missing.line, missing.column) == (11, 5)
    assert missing.reason == "missing required key 'tau'"


def test_missing_top_level_key_points_at_the_document() -> None:
    p = only_problem(replace_line(SMALL, "steps: 100\n", ""))
    assert (p.line, p.column, p.field) == (1, 1, "")
    assert p.reason == "missing required key 'steps'"
    assert str(p) == "s.yaml:1:1: missing required key 'steps'"


def test_wrong_type_a_quoted_number_is_not_a_number() -> None:
    p = only_problem(replace_line(SMALL, "rate: 0.01", "rate: '0.01'"))
    assert (p.line, p.column, p.field) == (8, 11, "pains.hunger.rate")
    assert p.reason == "expected a number, got '0.01'"
    p = only_problem(replace_line(SMALL, "steps: 100", 'steps: "4"'))
    assert (p.line, p.column, p.field) == (3, 8, "steps")
    assert p.reason == "expected an integer, got '4'"


def test_wrong_type_abc_and_bool() -> None:
    p = only_problem(replace_line(SMALL, "tau: 4", "tau: abc"))
    assert (p.field, p.reason) == ("resources.food.tau", "expected a number, got 'abc'")
    p = only_problem(replace_line(SMALL, "steps: 100", "steps: true"))
    assert (p.field, p.reason) == ("steps", "expected an integer, got true")


def test_bad_value_non_positive_tau_and_negative_rate() -> None:
    p = only_problem(replace_line(SMALL, "tau: 4", "tau: 0"))
    assert (p.line, p.column, p.field) == (11, 10, "resources.food.tau")
    assert p.reason.startswith("must be > 0")
    p = only_problem(replace_line(SMALL, "rate: 0.01", "rate: -0.5"))
    assert (p.line, p.column, p.field) == (8, 11, "pains.hunger.rate")
    assert p.reason.startswith("must be >= 0")


def test_infinity_is_not_a_rate() -> None:
    p = only_problem(replace_line(SMALL, "rate: 0.01", "rate: .inf"))
    assert p.field == "pains.hunger.rate" and "finite" in p.reason


def test_bad_mode_and_format() -> None:
    found = problems_of(
        replace_line(SMALL, "format: 1", "format: 2") + "environment: {mode: gradd}\n"
    )
    assert [(p.line, p.field) for p in found] == [(1, "format"), (17, "environment.mode")]
    assert "expected 1, got 2" in found[0].reason
    assert "'normal' or 'graded'" in found[1].reason and "'gradd'" in found[1].reason


def test_invalid_name_key_points_at_the_key() -> None:
    p = only_problem(replace_line(SMALL, "  hunger:", "  9hunger:"))
    assert (p.line, p.column, p.field) == (7, 3, "pains.9hunger")
    assert "not a valid name" in p.reason


def test_all_problems_are_reported_sorted_by_line() -> None:
    text = replace_line(SMALL, "steps: 100", "steps: -1")
    text = replace_line(text, "tau: 4", "tau: x")
    text = replace_line(text, "rate: 0.01", "rate: 0.01\n    colour: red")
    found = problems_of(text)
    assert [p.line for p in found] == sorted(p.line or 0 for p in found)
    assert {p.field for p in found} == {"steps", "pains.hunger.colour", "resources.food.tau"}


# --- limits -----------------------------------------------------------------------------------


def test_too_many_steps() -> None:
    p = only_problem(replace_line(SMALL, "steps: 100", "steps: 100000001"))
    assert (p.line, p.column, p.field) == (3, 8, "steps")
    assert p.reason == "must be <= 100000000, got 100000001"


def test_too_long_name() -> None:
    long = "F" * 65
    first, second = problems_of(SMALL.replace("Food", long))
    assert (second.field, second.line) == ("rules[0].sensor", 13)
    p = first
    assert (p.line, p.column, p.field) == (4, 11, "sensors[0]")
    assert "at most 64 characters" in p.reason


def test_too_many_sensors() -> None:
    names = ", ".join(f"S{i}" for i in range(1001))
    p = only_problem(
        replace_line(SMALL, "sensors: [Food]", f"sensors: [Food, {names}]").replace(
            "[Food, S0,", "[Food,"
        )
    )
    assert (p.line, p.column, p.field) == (4, 10, "sensors")
    assert p.reason == "at most 1000 items allowed, got 1001"


# --- files ------------------------------------------------------------------------------------


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.yaml"
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    (p,) = info.value.problems
    assert (p.file, p.line, p.column) == (str(path), None, None)
    assert p.reason.startswith("cannot read file")
    assert str(p).startswith(f"{path}: cannot read file")


def test_a_directory_is_not_a_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError):
        load_scenario(tmp_path)


def test_file_problems_name_the_path_as_given(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(replace_line(SMALL, "tau: 4", "tau: -4"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    assert str(info.value) == f"{path}:11:10: resources.food.tau: must be > 0, got -4"


# --- fuzzing ----------------------------------------------------------------------------------


def _only_scenario_errors(data: str | bytes) -> None:
    try:
        parse_scenario(data)
    except ScenarioError as exc:
        assert exc.problems
        assert all(isinstance(str(p), str) for p in exc.problems)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_raise_only_scenario_errors(data: bytes) -> None:
    _only_scenario_errors(data)


_YAMLISH = st.text(
    alphabet=list("abc:- \n\t[]{},&*!#'\"|>?%@`01.e") + ["\u00e9", "\x00"], max_size=200
)


@settings(max_examples=300, deadline=None)
@given(_YAMLISH)
def test_random_yaml_like_text_raises_only_scenario_errors(text: str) -> None:
    _only_scenario_errors(text)


@settings(max_examples=200, deadline=None)
@given(st.integers(min_value=0, max_value=len(SMALL) - 1), st.text(max_size=8))
def test_mutated_scenarios_raise_only_scenario_errors(at: int, junk: str) -> None:
    _only_scenario_errors(SMALL[:at] + junk + SMALL[at + 1 :])


def test_control_character_is_reported_at_its_position() -> None:
    p = only_problem(replace_line(SMALL, "name: small", "name: sm\x01ll"))
    assert (p.line, p.column, p.field) == (2, 9, "")
    assert p.reason == "character U+0001 is not allowed in YAML"


@pytest.mark.parametrize(
    ("text", "value"),
    [("010", 10), ("-010", -10), ("0o10", 8), ("0x1F", 31), ("+5", 5), ("1e3", 1000.0),
     (".5", 0.5), ("1.", 1.0), ("0b11", "0b11"), ("1_0", "1_0"), ("1_0.5", "1_0.5"),
     ("1:30", "1:30"), ("0O10", "0O10")],
)
def test_numbers_follow_the_yaml_1_2_core_schema(text, value):
    """Issue 32 A5: PyYAML's 1.1 numbers (010 is 8, 0b11 is 3, 1_0 is 10) are not read."""
    from cogarch.scenario.loader import read_yaml

    doc = read_yaml(f"v: {text}", source="x.yaml")
    assert not doc.problems and doc.data == {"v": value}
    assert type(doc.data["v"]) is type(value)


def test_set_reads_numbers_as_yaml_1_2(capsys):
    """``--set`` goes through the same reader: ``bins=010`` is 10; ``1_0`` is refused."""
    from cogarch.run.overrides import _set_value

    assert _set_value("010") == (10, None)
    assert _set_value("0o10") == (8, None)
    from cli_helpers import cli

    code, _, err = cli(["run", "paper-6", "--agent", "q", "--set", "bins=1_0", "--steps", "10",
                        "--quiet"], capsys)
    assert code == 2 and "bins" in err and "Traceback" not in err, err


def test_too_many_resources_says_how_many(tmp_path, capsys):
    """Issue 25's attack, finding F18 and issue 22 item 5:
    --set read like a scenario file, clear messages."""
    lines = ["format: 1", "name: big", "steps: 50", "sensors: [Food]", "motors: [Eat]",
             "pains: {hunger: {rate: 0.1}}", "resources:"]
    lines += [f"  r{i}: {{tau: 2}}" for i in range(1001)]
    lines += ["rules:", "  - {sensor: Food, motor: Eat, relieves: hunger}"]
    path = tmp_path / "big.yaml"
    path.write_text("\n".join(lines) + "\n")
    code, out, err = cli(["validate", str(path)], capsys)
    assert code == 2
    assert "resources: at most 1000 items allowed, got 1001" in out + err
