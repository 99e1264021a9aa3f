"""Every world meets one contract (cogarch.world.protocol), and every agent runs on every world."""

from __future__ import annotations

import pytest

from cogarch.agents import AGENTS
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World, WorldProtocol, open_world


def _worlds() -> list:
    """One scenario of each world kind; a kind whose extra is missing is skipped."""
    worlds = [pytest.param(chain_scenario(4, mode="graded"), id="yaml-chain")]
    try:
        import crafter  # noqa: F401
    except ImportError:
        worlds.append(pytest.param(None, id="crafter",
                                   marks=pytest.mark.skip(reason="needs the crafter extra")))
    else:
        from cogarch.scenario.builtin import resolve_scenario

        worlds.append(pytest.param(resolve_scenario("crafter:area=16,length=80"), id="crafter"))
    return worlds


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
    result = run(scenario, name, steps=120, seed=5, keep_pain=True)
    again = run(scenario, name, steps=120, seed=5, keep_pain=True)
    assert isinstance(result.world, WorldProtocol)
    assert result.record["steps"] == 120  # primitive steps, whatever an action takes
    assert len(result.pain) == 120
    assert result.pain.tolist() == again.pain.tolist()  # same seed, same run
    assert result.record.get("world") == again.record.get("world")
