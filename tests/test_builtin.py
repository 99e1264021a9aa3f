"""Built-in scenarios: generated files are current and load back to the built-ins."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.paper import shipped
from cogarch.scenario import Scenario, load_scenario
from cogarch.scenario.builtin import BUILTIN, builtin_scenario, chain_scenario, resolve_scenario
from cogarch.scenario.render import render_scenario
from cogarch.world import World

ROOT = Path(__file__).resolve().parent.parent


def test_shipped_files_are_current():
    for rel, text in shipped.scenario_files().items():
        assert (ROOT / rel).read_text(encoding="utf-8") == text, (
            f"{rel} is stale: run python tools/regen/make_scenarios.py"
        )


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_shipped_file_loads_to_the_builtin(name):
    assert load_scenario(ROOT / "scenarios" / f"{name}.yaml") == builtin_scenario(name)
    assert resolve_scenario(name) == builtin_scenario(name)


def test_chain_structure_and_generic_names():
    rules = World(chain_scenario(20)).rules
    assert rules.sensors[:6] == ("Food", "Grocery", "Bank", "Office", "School", "Sandbox")
    assert rules.sensors[-1] == "Object20" and len(rules.resources) == 19
    assert rules.rules[-1].consumes == () and rules.rules[0].relieves == 0
    for lower, upper in zip(rules.rules, rules.rules[1:]):
        assert (upper.restores,) == lower.consumes


def test_render_round_trips_with_stages_and_agents():
    from cogarch.scenario import parse_scenario

    data = chain_scenario(3).model_dump()
    data["environment"]["stages"] = [
        {"at": 0, "add": ["Food", "Grocery"]},
        {"at": 50, "add": ["Bank"]},
    ]
    data["agents"] = {"oracle": {"scarce": 0.4}}
    sc = Scenario.model_validate(data)
    assert parse_scenario(render_scenario(sc)) == sc
