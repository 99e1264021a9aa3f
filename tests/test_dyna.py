"""Dyna-Q with prioritized sweeping: the model and the sweep by hand, learning, determinism."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from cogarch.agents import agent_params
from cogarch.agents.dyna import DynaAgent, DynaParams, SweepingModel
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from tests.test_falcon_agent import eat_when_hungry

BOTH = np.array([0, 1])


def two_states(theta: float = 0.0) -> SweepingModel:
    m = SweepingModel(n_actions=2, discount=0.5, initial_q=0.0, theta=theta)
    assert m.add_state(BOTH) == 0 and m.add_state(BOTH) == 1
    return m


def test_direct_update_and_sweep_by_hand():
    # State 0, action 0: reward 1, to state 1. State 1, action 0: reward 0, back to state 0.
    m = two_states()
    m.observe(0, 0, 1.0, 1)
    assert m.q[0][0] == 1.0 and m.v[0] == 1.0  # 1 + 0.5 * V(1) = 1 + 0
    assert m.queued == {}  # nothing leads to state 0 yet
    m.observe(1, 0, 0.0, 0)
    assert m.q[1][0] == 0.5 and m.v[1] == 0.5  # 0 + 0.5 * V(0)
    # V(1) rose by 0.5; its predecessor (0, 0) goes there always: priority 0.5 * 1 * 0.5
    assert m.queued == {0: 0.25}
    assert m.plan(1) == 1
    assert m.q[0][0] == 1.25  # 1 + 0.5 * 0.5
    assert m.queued == {2: 0.125}  # pair (1, 0): 0.5 * 1 * (1.25 - 1)
    m.plan(1000)
    # the fixed point: Q00 = 1 + 0.5 Q10, Q10 = 0.5 Q00 -> Q00 = 4/3, Q10 = 2/3
    assert m.q[0][0] == pytest.approx(4 / 3) and m.q[1][0] == pytest.approx(2 / 3)
    assert m.queued == {}


def test_sweeping_priority_weighs_the_change_by_the_transition_probability():
    # Pair (0, 1) leads to state 1 half the time and to state 2 the other half: when V(1) rises
    # by dV, its backup can change by at most gamma p(1 | 0, 1) dV = 0.5 * 0.5 * dV, not 0.5 dV.
    m = SweepingModel(n_actions=2, discount=0.5, initial_q=0.0, theta=0.0)
    for _ in range(3):
        m.add_state(BOTH)
    m.observe(0, 1, 0.0, 1)
    m.observe(0, 1, 0.0, 2)
    assert m.successors[1] == {1: 1, 2: 1} and m.queued == {}
    m.observe(1, 0, 1.0, 2)  # Q(1, 0) = 1: V(1) rises by 1
    assert m.v[1] == 1.0
    assert m.queued == {1: 0.25}
    # a threshold between gamma p dV and gamma dV keeps the pair out of the queue
    t = SweepingModel(n_actions=2, discount=0.5, initial_q=0.0, theta=0.3)
    for _ in range(3):
        t.add_state(BOTH)
    t.observe(0, 1, 0.0, 1)
    t.observe(0, 1, 0.0, 2)
    t.observe(1, 0, 1.0, 2)
    assert t.queued == {}
    # three of four visits to state 1: p = 3/4
    m.observe(0, 1, 0.0, 1)
    m.observe(0, 1, 0.0, 1)
    m.plan(1000)
    before = m.v[1]
    m.observe(1, 0, 3.0, 2)  # Q(1, 0) = (1 + 3) / 2 = 2: V(1) rises by 1 again
    assert m.v[1] - before == 1.0
    assert m.queued[1] == 0.5 * 0.75 * 1.0


def test_model_is_the_sample_average():
    m = two_states()
    m.observe(1, 0, 0.0, 1)  # V(1) stays 0 (Q10 = 0 + 0.5 * 0)
    m.observe(0, 1, 1.0, 1)
    m.observe(0, 1, 0.0, 0)
    assert m.visits[1] == 2 and m.successors[1] == {1: 1, 0: 1}
    assert m.reward_sum[1] == 1.0
    # r_bar = 0.5; 0.5 * (0.5 V(1) + 0.5 V(0)) with V(0) = Q01 itself before this backup (1.0)
    assert m.q[0][1] == pytest.approx(0.5 + 0.5 * (0.5 * 0.0 + 0.5 * 1.0))
    assert m.pairs == 2


def test_theta_keeps_small_changes_out_and_invisible_actions_out_of_v():
    m = two_states(theta=0.3)
    m.observe(0, 0, 1.0, 1)
    m.observe(1, 0, 0.0, 0)
    assert m.queued == {}  # priority 0.25 is below theta
    m3 = SweepingModel(n_actions=3, discount=0.5, initial_q=5.0, theta=0.0)
    s = m3.add_state(np.array([0]))
    m3.observe(s, 0, 1.0, s)
    assert m3.v[s] == m3.q[s][0] < 5.0  # actions 1 and 2 are invisible: not in V
    m3.see(s, np.array([0, 1]))
    assert m3.v[s] == 5.0  # a newly visible action brings its optimistic value


def test_learns_eat_when_hungry_near_the_oracle():
    sc = eat_when_hungry()
    oracle = run(sc, "oracle", seed=1).record["tail_pain"]
    for s in range(1, 6):
        assert run(sc, "dyna", seed=s).record["tail_pain"] <= 1.5 * oracle


def test_same_seed_same_run_and_traced_planning():
    sc = chain_scenario(6, steps=800)
    a, b = [], []
    r1 = run(sc, "dyna", seed=2, emit=a.append, keep_pain=True)
    r2 = run(sc, "dyna", seed=2, emit=b.append, keep_pain=True)
    assert np.array_equal(r1.pain, r2.pain)
    assert [e.to_dict() for e in a] == [e.to_dict() for e in b]
    assert {e.reason for e in a} == {"explore", "exploit"}
    assert all(e.agent == "dyna" and e.q_values and e.td_error is not None for e in a)
    assert a[-1].extra["model_pairs"] == r1.agent.model.pairs
    assert a[-1].extra["states"] == len(r1.agent.model.q)
    assert all(0 <= e.extra["planning_updates"] <= 10 for e in a)
    assert sum(e.extra["planning_updates"] for e in a) > 0


def test_parameters_from_the_scenario_block():
    sc = chain_scenario(6, steps=100).model_copy(
        update={"agents": {"dyna": {"planning_steps": 0, "bins": 3}}})
    events = []
    res = run(sc, "dyna", seed=1, emit=events.append)
    assert isinstance(res.agent, DynaAgent) and res.agent.params == DynaParams(
        planning_steps=0, bins=3)
    assert all(e.extra["planning_updates"] == 0 for e in events)
    with pytest.raises(ValidationError):
        agent_params("dyna", {"planning": 3})
    with pytest.raises(ValidationError):
        agent_params("dyna", {"theta": -1})
