"""Every world meets one contract (cogarch.world.protocol), and every agent runs on every world."""

from __future__ import annotations

import pytest

from cogarch.agents import AGENTS
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World, WorldProtocol, open_world


def _worlds() -> list:
    """(id, scenario) of one world of each kind; a kind whose extra is missing is skipped."""
    return [pytest.param(chain_scenario(4, mode="graded"), id="yaml-chain")]


def test_the_yaml_world_meets_the_protocol():
    world = open_world(chain_scenario(3))
    assert isinstance(world, World)
    assert isinstance(world, WorldProtocol)
    assert world.summary() is None


@pytest.mark.parametrize("scenario", _worlds())
@pytest.mark.parametrize("name", sorted(AGENTS))
def test_every_agent_runs_on_every_world(name, scenario):
    if AGENTS[name].module.startswith("cogarch.agents.deep."):
        pytest.importorskip("sb3_contrib")  # the rl extra
    result = run(scenario, name, steps=120, seed=5)
    again = run(scenario, name, steps=120, seed=5)
    assert isinstance(result.world, WorldProtocol)
    assert result.record["steps"] == 120
    assert len(result.pain) == 120
    assert result.pain.tolist() == again.pain.tolist()  # same seed, same run
