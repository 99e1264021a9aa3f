"""Every registered agent meets the agent contract (cogarch.agents.check) on shipped worlds."""

from __future__ import annotations

import pytest

from cogarch.agents import AGENTS, agent_params, make_agent
from cogarch.agents.check import ContractError, check_agent, check_graph
from cogarch.concepts import truth_graph
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World


@pytest.mark.parametrize("mode", ["normal", "graded"])
@pytest.mark.parametrize("name", sorted(AGENTS))
def test_registered_agent_meets_the_contract(name, mode):
    sc = chain_scenario(6, mode=mode)
    rules = World(sc).rules
    check_agent(lambda: make_agent(name, params=agent_params(name), rules=rules), sc,
                steps=300, seed=4)


class _Cheater:
    """Picks an action that is not visible in graded worlds."""

    name = "cheater"

    def reset(self, *, knowledge, rng, emit=None):
        self.n = knowledge.n_actions

    def act(self, observation):
        return self.n - 1

    def learn(self, before, action, after):
        pass


def test_checker_catches_invisible_actions():
    with pytest.raises(ContractError, match="not visible"):
        check_agent(_Cheater, chain_scenario(6, mode="graded"), steps=5)


def test_checker_catches_missing_events():
    with pytest.raises(ContractError, match="events emitted"):
        check_agent(_Cheater, chain_scenario(6, mode="normal"), steps=5)


def test_truth_graph_follows_the_schema():
    g = truth_graph(World(chain_scenario(6)).rules)
    check_graph(g)
    assert g.number_of_nodes() == 1 + 5 + 6 + 5  # pains, resources, goals, abstract pains
    g.edges["goal:Eat@Food", "pain:hunger"]["weight"] = 1.5
    with pytest.raises(ContractError, match="weight"):
        check_graph(g)
