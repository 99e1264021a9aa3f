"""What the RL learners share: reward, readings, epsilon schedule, masked epsilon-greedy."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.agents.qlearning import QLearningAgent, QParams
from cogarch.rl import (
    EpsilonSchedule,
    epsilon_greedy,
    greedy_index,
    readings,
    reward,
    state_key,
)
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World


def test_reward_by_hand():
    sc = chain_scenario(2, mode="normal")
    world = World(sc)
    obs = world.reset(rng=np.random.default_rng(0))
    nxt = world.step(world.rules.action("Food", "Buy"))  # no rule: hunger only grows
    assert nxt.pain == pytest.approx(0.02)
    assert reward(obs, nxt) == pytest.approx(0.98)
    assert reward(obs, nxt, "change") == pytest.approx(0.5 - 0.01)


def test_readings_and_bins():
    sc = chain_scenario(3, mode="graded")
    obs = World(sc).reset(rng=np.random.default_rng(0))
    assert readings(obs).tolist() == [1.0, 0.0, 0.0]  # stock of level 3 not visible yet
    key = np.frombuffer(state_key(obs, bins=4), dtype=np.int16).tolist()
    assert key == [3, 0, 0]


def test_schedule_by_run_fraction_by_hand():
    s = EpsilonSchedule(start=0.5, floor=0.005, explore_fraction=0.5, horizon=20_000)
    assert s(0) == 0.5
    assert s(5_000) == pytest.approx(0.5 - 0.495 * 0.5)  # 0.2525
    assert s(9_999) == pytest.approx(0.005 + 0.495 / 10_000)
    assert s(10_000) == 0.005 and s(19_999) == 0.005
    assert s.floor_at == 10_000
    assert EpsilonSchedule(explore_fraction=0.0, horizon=100)(0) == 0.005


def test_schedule_per_step_by_hand():
    s = EpsilonSchedule(start=0.5, floor=0.005, per_step=0.0005, horizon=20_000)
    assert s(100) == pytest.approx(0.45)
    assert s(989) == pytest.approx(0.0055)
    assert s(990) == pytest.approx(0.005) and s(5_000) == 0.005
    assert s.floor_at == pytest.approx(990)


def test_epsilon_greedy_is_masked_and_breaks_ties_at_random():
    rng = np.random.default_rng(0)
    actions = np.array([2, 5, 7])
    q = np.array([0.1, 0.9, 0.3])
    assert {epsilon_greedy(q, actions, epsilon=0.0, rng=rng) for _ in range(20)} == {
        (5, "exploit")}
    picks = {epsilon_greedy(q, actions, epsilon=1.0, rng=rng) for _ in range(200)}
    assert picks == {(2, "explore"), (5, "explore"), (7, "explore")}
    tied = np.array([0.9, 0.2, 0.9])
    assert {greedy_index(tied, rng) for _ in range(100)} == {0, 2}
    # a unique maximum draws nothing from the generator
    before = rng.bit_generator.state
    assert greedy_index(q, rng) == 1 and rng.bit_generator.state == before


def test_q_schedule_follows_the_run_and_its_preset():
    agent = QLearningAgent()
    run(chain_scenario(6, steps=2000), agent, seed=1)
    assert agent.schedule.floor_at == 1000
    old = QLearningAgent(QParams(preset="cogarch-0.1"))
    run(chain_scenario(6, steps=2000), old, seed=1)
    assert old.schedule.floor_at == pytest.approx(990)
    assert QParams(preset="cogarch-0.1", epsilon_decay=0.001).epsilon_decay == 0.001
