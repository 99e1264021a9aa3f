"""Hints for a scenario's author: did-you-mean for typos, warnings for unwinnable worlds,
built-in names (paper-N) wherever a scenario is taken."""

from __future__ import annotations

import pytest
from cli_helpers import cli

from cogarch.errors import ScenarioError
from cogarch.scenario import parse_scenario
from cogarch.scenario.builtin import chain_scenario, resolve_scenario
from cogarch.scenario.checks import did_you_mean, scenario_warnings

BASE = """\
format: 1
name: t
steps: 100
sensors: [Food, Grocery]
motors: [Eat, Buy]
pains:
  hunger: {rate: 0.02, threshold: 0.2}
resources:
  food: {tau: 4}
rules:
  - {sensor: Food, motor: Eat, relieves: hunger, consumes: food}
"""


def problems(text: str) -> list[str]:
    with pytest.raises(ScenarioError) as exc:
        parse_scenario(text, source="t.yaml")
    return [str(p) for p in exc.value.problems]


def test_an_unknown_key_close_to_a_known_one_says_did_you_mean():
    (msg,) = problems(BASE.replace("threshold: 0.2", "thresold: 0.2"))
    assert msg.startswith("t.yaml:7:24: pains.hunger.thresold: unknown key 'thresold' "
                          "(did you mean 'threshold'? known: ")


def test_an_unknown_name_close_to_a_known_one_says_did_you_mean():
    (msg,) = problems(BASE.replace("relieves: hunger", "relieves: hungr"))
    assert "unknown pain 'hungr' (did you mean 'hunger'? known: hunger)" in msg


def test_no_suggestion_for_a_name_like_nothing_known():
    assert did_you_mean("zzz", ["hunger", "food"]) == ""
    assert did_you_mean("Food", ["food"]) == "did you mean 'food'? "


def test_a_resource_consumed_and_never_restored_is_warned_about():
    sc = parse_scenario(BASE)
    assert scenario_warnings(sc) == [
        (("rules", 0, "consumes"),
         "resource 'food' is consumed by rules[0] (Eat@Food) but no rule restores it: it runs "
         "out for good, and then the pain it serves cannot be kept down")]
    fixed = parse_scenario(BASE + "  - {sensor: Grocery, motor: Buy, restores: food}\n")
    assert scenario_warnings(fixed) == []
    assert all(scenario_warnings(chain_scenario(n)) == [] for n in (1, 2, 6, 18))
    assert all(scenario_warnings(chain_scenario(n), unused=True) == [] for n in (1, 6, 18))


def test_the_warning_names_every_rule_that_consumes_the_resource():
    sc = parse_scenario(BASE
                        + "  - {sensor: Grocery, motor: Eat, relieves: hunger, consumes: food}\n"
                        + "  - {sensor: Grocery, motor: Buy, consumes: food}\n")
    ((path, reason),) = scenario_warnings(sc)
    assert path == ("rules", 0, "consumes")
    assert ("consumed by rules[0] (Eat@Food), rules[1] (Eat@Grocery) and rules[2] (Buy@Grocery) "
            "but no rule restores it") in reason


UNRELIEVED = BASE.replace("  hunger: {rate: 0.02, threshold: 0.2}\n",
                          "  hunger: {rate: 0.02, threshold: 0.2}\n  thirst: {rate: 0.03}\n")
FIXED = UNRELIEVED + "  - {sensor: Grocery, motor: Buy, restores: food}\n"


def test_a_pain_no_rule_relieves_is_warned_about_with_its_line(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(FIXED)
    code, out, err = cli(["validate", str(path)], capsys)
    assert code == 0 and out == f"{path}: ok (t, 2 rules)\n"
    assert err == (f"warning: {path}:8:3: pains.thirst: pain 'thirst' is relieved by no rule: it "
                   "grows to its max (1) and stays there, whatever the agent does\n")
    # A pain that never rises is no problem.
    quiet = parse_scenario(FIXED.replace("thirst: {rate: 0.03}", "thirst: {rate: 0}"))
    assert scenario_warnings(quiet, unused=True) == []


def test_validate_warns_about_what_does_nothing_and_run_does_not(tmp_path, capsys):
    text = FIXED.replace("thirst: {rate: 0.03}", "thirst: {rate: 0}").replace(
        "sensors: [Food, Grocery]", "sensors: [Food, Grocery, Stone]").replace(
        "motors: [Eat, Buy]", "motors: [Eat, Buy, Kick]").replace(
        "  food: {tau: 4}\n", "  food: {tau: 4}\n  spare: {tau: 2}\n")
    text += "  - {sensor: Stone, motor: Buy, restores: spare}\n"
    path = tmp_path / "t.yaml"
    path.write_text(text)
    code, _, err = cli(["validate", str(path)], capsys)
    assert code == 0
    assert err.splitlines() == [
        f"warning: {path}:5:20: motors[2]: motor 'Kick' is in no rule: acting on it does "
        "nothing (fine for a distractor)",
        f"warning: {path}:11:3: resources.spare: resource 'spare' is consumed by no rule "
        "(restored by rules[2] (Buy@Stone), to no effect): its availability changes nothing",
    ]
    code, _, err = cli(["run", str(path), "--agent", "random", "--quiet"], capsys)
    assert code == 0 and "warning" not in err


def test_validate_prints_the_warning_and_still_exits_0(tmp_path, capsys):
    path = tmp_path / "t.yaml"
    path.write_text(BASE)
    code, out, err = cli(["validate", str(path)], capsys)
    assert code == 0
    assert out == f"{path}: ok (t, 1 rule)\n"
    assert err.splitlines() == [
        f"warning: {path}:4:17: sensors[1]: sensor 'Grocery' is in no rule: acting on it does "
        "nothing (fine for a distractor)",
        f"warning: {path}:5:15: motors[1]: motor 'Buy' is in no rule: acting on it does nothing "
        "(fine for a distractor)",
        f"warning: {path}:11:60: rules[0].consumes: resource 'food' is consumed by rules[0] "
        "(Eat@Food) but no rule restores it: it runs out for good, and then the pain it serves "
        "cannot be kept down",
    ]


def test_validate_takes_built_in_names(capsys):
    code, out, err = cli(["validate", "paper-6", "paper-7", "scenarios/paper-10.yaml"], capsys)
    assert code == 0, err
    assert out.splitlines() == ["paper-6: ok (paper-6, 6 rules)", "paper-7: ok (paper-7, 7 rules)",
                                "scenarios/paper-10.yaml: ok (paper-10, 10 rules)"]


def test_any_chain_size_is_a_built_in_name_like_sweep_levels():
    assert resolve_scenario("paper-7") == chain_scenario(7)
    assert resolve_scenario("paper-6") == chain_scenario(6)


@pytest.mark.parametrize(
    "command",
    [
        ["run", "--steps", "10", "--quiet"],
        ["compare", "--agents", "random", "--seeds", "1", "--steps", "10", "-w", "1", "-q"],
        ["validate"],
    ],
)
def test_a_built_in_name_wins_over_a_folder_of_that_name(command, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper-6").mkdir()
    (tmp_path / "other").mkdir()
    code, out, err = cli([*command, "paper-6"], capsys)
    assert code == 0, err
    assert resolve_scenario("paper-6") == chain_scenario(6)
    code, out, err = cli([*command, "other"], capsys)  # a folder that is no built-in name
    assert code == 2 and "other: cannot read file: is a folder" in err
    (tmp_path / "paper-7").write_text("format: 1\n")  # an existing file still wins
    code, out, err = cli([*command, "paper-7"], capsys)
    assert code == 2 and "paper-7:1:1" in err


@pytest.mark.parametrize("command", [["run"], ["validate"], ["compare"]])
def test_an_unknown_scenario_name_lists_the_built_in_ones(command, capsys):
    code, out, err = cli([*command, "paper6"], capsys)
    assert code == 2 and out == ""
    assert err == ("error: paper6: no such file, and not a built-in scenario (did you mean "
                   "'paper-6'? built-in: paper-N, the N-level chain, N from 1 to 200; the paper's "
                   "sizes are paper-6, paper-10, paper-14, paper-18; crafter (the crafter "
                   "extra; options as crafter:length=N,area=N,actions=macro|primitive))\n"
                   if command != ["validate"] else
                   "paper6: no such file, and not a built-in scenario (did you mean 'paper-6'? "
                   "built-in: paper-N, the N-level chain, N from 1 to 200; the paper's sizes are "
                   "paper-6, paper-10, paper-14, paper-18; crafter (the crafter extra; options "
                   "as crafter:length=N,area=N,actions=macro|primitive))\n")
    assert "Traceback" not in err


def test_a_missing_yaml_file_still_says_it_cannot_be_read(capsys):
    code, _, err = cli(["run", "nosuch.yaml"], capsys)
    assert code == 2 and "nosuch.yaml: cannot read file" in err


def test_a_warned_run_reads_its_scenario_file_once(tmp_path, capsys, monkeypatch):
    """The warnings' positions come from the one read of the file (the loader places them)."""
    import cogarch.scenario.loader as loader

    path = tmp_path / "t.yaml"
    path.write_text(FIXED)
    reads: list[str] = []
    real = loader.open_regular

    def counted(p, *args, **kwargs):
        reads.append(str(p))
        return real(p, *args, **kwargs)

    monkeypatch.setattr(loader, "open_regular", counted)
    code, _, err = cli(["run", str(path), "--agent", "random", "--steps", "20", "--quiet"],
                       capsys)
    assert code == 0, err
    assert err == (f"warning: {path}:8:3: pains.thirst: pain 'thirst' is relieved by no rule: it "
                   "grows to its max (1) and stays there, whatever the agent does\n")
    assert reads == [str(path)]
