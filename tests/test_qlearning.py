"""Tabular Q-learning baseline: discretisation, the update by hand, learning, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.agents import agent_params
from cogarch.agents.qlearning import QLearningAgent, QParams
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World
from tests.test_falcon_agent import eat_when_hungry


def _start(sc, params=None):
    world = World(sc)
    obs = world.reset(rng=np.random.default_rng(0))
    agent = QLearningAgent(params)
    agent.reset(knowledge=world.knowledge(), rng=np.random.default_rng(1))
    return world, obs, agent


def test_state_key_bins_each_reading():
    sc = chain_scenario(3, mode="normal")
    _, obs, agent = _start(sc, QParams(bins=4))
    # availabilities are 1.0 (top bin 3) and hunger is 0.0 (bin 0)
    assert np.frombuffer(agent.key(obs), dtype=np.int16).tolist() == [3, 3, 0]


def test_update_by_hand():
    sc = chain_scenario(1, mode="normal")  # one action: Eat@Food
    world, obs, agent = _start(sc, QParams(alpha=0.5, discount=0.9, initial_q=0.0))
    a = agent.act(obs)
    after = world.step(a)
    agent.learn(obs, a, after)
    # r = 1 - 0.02; Q' of the next state is 0: Q = 0.5 * 0.98.
    assert agent.table[agent.key(obs)][a] == pytest.approx(0.5 * (1 - after.pain))


def test_optimistic_default_initial_value():
    sc = chain_scenario(2, mode="normal")
    _, obs, agent = _start(sc, QParams(discount=0.8))
    agent.act(obs)
    assert agent.table[agent.key(obs)] == pytest.approx(np.full(4, 5.0))


def test_learns_eat_when_hungry():
    sc = eat_when_hungry()
    oracle = run(sc, "oracle", seed=1).record["tail_pain"]
    for s in range(1, 4):
        assert run(sc, "q", seed=s).record["tail_pain"] <= 1.5 * oracle


def test_same_seed_same_run_and_events():
    sc = chain_scenario(6, steps=500)
    a, b = [], []
    r1 = run(sc, "q", seed=2, emit=a.append, keep_pain=True)
    r2 = run(sc, "q", seed=2, emit=b.append, keep_pain=True)
    assert np.array_equal(r1.pain, r2.pain)
    assert [e.to_dict() for e in a] == [e.to_dict() for e in b]
    assert all(e.agent == "q" and e.td_error is not None and e.q_values for e in a)
    assert {e.reason for e in a} == {"explore", "exploit"}


def test_sarsa_option_and_parameters():
    sc = chain_scenario(6, steps=300)
    res = run(sc, QLearningAgent(QParams(rule="sarsa")), seed=1)
    assert res.record["steps"] == 300 and res.record["mean_pain"] > 0
    assert agent_params("q", {"bins": 3}).bins == 3
    with pytest.raises(ValueError):
        agent_params("q", {"bins": 0})
