"""Rules richer than one resource: ``consumes`` as a list or mapping of units, ``requires`` for
what a rule needs but keeps; the format, the world, the truth and the ML agent's learning."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cogarch.concepts.evaluation import coverage, truth_graph
from cogarch.errors import ScenarioError
from cogarch.run.loop import run
from cogarch.run.spec import scenario_hash
from cogarch.scenario import load_scenario, parse_scenario
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World

ROOT = Path(__file__).resolve().parent.parent

TOOLS = """\
format: 1
name: tools
steps: 300
sensors: [Food, Tree, Ground, Cow]
motors: [Eat, Do, Make]
pains:
  hunger: {rate: 0.05, threshold: 0.2}
resources:
  meat: {tau: 2, initial_used: 4}
  wood: {tau: 2, initial_used: 4}
  axe: {tau: 1, initial_used: 1000}
rules:
  - {sensor: Food, motor: Eat, relieves: hunger, consumes: meat}
  - {sensor: Cow, motor: Do, restores: meat, amount: 2, requires: axe}
  - {sensor: Tree, motor: Do, restores: wood, amount: 2}
  - {sensor: Ground, motor: Make, restores: axe, consumes: {wood: 2}}
"""


def _problem(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, source="s.yaml")
    return str(info.value.problems[0])


def test_a_one_resource_scenario_keeps_its_hash_and_its_rules():
    sc = chain_scenario(6)
    dumped = sc.model_dump(mode="json")
    assert all("requires" not in r for r in dumped["rules"])  # dumps as it did before
    rule = World(sc).rules.rules[0]
    assert rule.consumes == (0,) and rule.units == (1,) and rule.requires == ()
    assert scenario_hash(sc) == scenario_hash(type(sc).model_validate(dumped))


def test_the_shipped_tech_tree_validates_and_holds_every_form():
    sc = load_scenario(ROOT / "scenarios" / "tech-tree.yaml")
    rt = World(sc).rules
    by_label = {rt.label(r.action): r for r in rt.rules}
    sword = by_label["MakeSword@Ground"]
    assert [rt.resources[c] for c in sword.consumes] == ["wood", "stone"]
    assert [rt.resources[c] for c in sword.requires] == ["table"]
    table = by_label["PlaceTable@Ground"]
    assert table.units == (2,)


def test_ml_learns_every_rule_of_the_shipped_tech_tree():
    sc = load_scenario(ROOT / "scenarios" / "tech-tree.yaml")
    result = run(sc, "ml", steps=1000, seed=1)
    assert result.record["learned_all_at"] is not None  # 178 with seed 1
    cov = coverage(result.graph, World(sc).rules)
    assert all(c.status == "learned" for c in cov.rules)


@pytest.mark.parametrize(
    ("old", "new", "where", "says"),
    [
        ("consumes: {wood: 2}", "consumes: {wood: 0}", "s.yaml:16:", "must be >= 1"),
        ("consumes: {wood: 2}", "consumes: {plank: 2}", "s.yaml:16:", "unknown resource 'plank'"),
        ("requires: axe", "requires: [axe, axe]", "s.yaml:14:", "requires names 'axe' twice"),
        ("requires: axe", "requires: 3", "s.yaml:14:", "expected a name or a list of names"),
        ("requires: axe", "requires: meat", "s.yaml:14:",
         "restores and requires the same resource 'meat'"),
        ("consumes: {wood: 2}", "consumes: [wood], requires: wood", "s.yaml:16:",
         "consumes and requires the same resource 'wood'"),
        ("consumes: {wood: 2}", "consumes: [wood, axe]", "s.yaml:16:",
         "restores and consumes the same resource 'axe'"),
    ],
)
def test_bad_inputs_name_the_file_line_and_column(old, new, where, says):
    message = _problem(TOOLS.replace(old, new))
    assert message.startswith(where), message
    assert says in message


def test_bad_input_on_the_command_line_exits_2(tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "bad.yaml"
    bad.write_text(TOOLS.replace("consumes: {wood: 2}", "consumes: {wood: -1}"))
    done = subprocess.run([sys.executable, "-m", "cogarch", "validate", str(bad)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert f"{bad}:16:" in done.stderr and "Traceback" not in done.stderr


def test_a_required_resource_gates_the_rule_and_is_kept():
    world = World(parse_scenario(TOOLS))
    rt = world.rules
    obs = world.reset(rng=np.random.default_rng(0))
    axe, wood = rt.resources.index("axe"), rt.resources.index("wood")
    hunt = rt.action("Cow", "Do")
    assert obs.availability[axe] == 0.0
    assert world.step(hunt).changed == ()  # no axe: nothing
    for _ in range(40):  # chop until the axe can be made (it takes 2 wood units)
        world.step(rt.action("Tree", "Do"))
    after = world.step(rt.action("Ground", "Make"))
    assert dict(after.changed)[axe] == pytest.approx(1.0)  # made: fully available
    assert dict(after.changed)[wood] < 0  # two units of wood used
    for _ in range(5):
        world.step(hunt)
    assert world.step(hunt).availability[axe] == 1.0  # kept, never used up


def test_several_inputs_are_each_drawn_and_each_used():
    text = TOOLS.replace("consumes: {wood: 2}", "consumes: {wood: 2, meat: 1}").replace(
        "amount: 2, requires: axe", "amount: 2")  # else axe -> meat -> axe: a cycle
    world = World(parse_scenario(text))
    rt = world.rules
    world.reset(rng=np.random.default_rng(1))
    make = rt.action("Ground", "Make")
    wood, meat = rt.resources.index("wood"), rt.resources.index("meat")
    k_before = (world._k[wood], world._k[meat])
    for _ in range(5000):  # found with probability f_wood x f_meat = exp(-2)^2 per try
        after = world.step(make)
        if after.changed:
            break
    assert {c for c, _ in after.changed} == {wood, meat, rt.resources.index("axe")}
    assert (world._k[wood], world._k[meat]) == (k_before[0] + 2, k_before[1] + 1)


def test_the_truth_holds_requires_edges_and_their_abstract_pains():
    sc = parse_scenario(TOOLS)
    g = truth_graph(World(sc).rules)
    assert g.edges["goal:Do@Cow", "resource:axe"]["kind"] == "requires"
    assert g.has_edge("abstract:axe", "resource:axe")


def test_ml_learns_a_kept_tool_from_experience():
    sc = parse_scenario(TOOLS)
    result = run(sc, "ml", steps=3000, seed=2, keep_pain=True)
    graph = result.graph
    assert graph.edges["goal:Do@Cow", "resource:axe"]["kind"] == "requires"
    cov = coverage(graph, World(sc).rules)
    assert {c.rule: c.status for c in cov.rules}["Do@Cow"] in ("learned", "missing")
    again = run(sc, "ml", steps=3000, seed=2, keep_pain=True)
    assert again.pain.tolist() == result.pain.tolist()


def test_the_oracle_plans_through_a_required_tool():
    sc = parse_scenario(TOOLS)
    oracle = run(sc, "oracle", steps=3000, seed=2).record["tail_pain"]
    rand = run(sc, "random", steps=3000, seed=2).record["tail_pain"]
    assert oracle < rand
