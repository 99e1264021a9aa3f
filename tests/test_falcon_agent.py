"""TD-FALCON as an agent: the TD rule, encoding, events, graded growth, options, learning."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from pydantic import ValidationError

from cogarch.agents import agent_params, make_agent
from cogarch.agents.falcon import FalconParams, TDFalconAgent
from cogarch.agents.falcon.agent import q_update, td_target
from cogarch.agents.falcon.encoding import state_vector
from cogarch.rl import reward
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Scenario
from cogarch.world import World


def eat_when_hungry(steps: int = 3000) -> Scenario:
    """One level: Eat@Food relieves hunger; the three other pairs do nothing."""
    return Scenario.model_validate(
        {
            "format": 1,
            "name": "eat-when-hungry",
            "steps": steps,
            "sensors": ["Food", "Stone"],
            "motors": ["Eat", "Throw"],
            "pains": {"hunger": {"rate": 0.05, "threshold": 0.2}},
            "rules": [{"sensor": "Food", "motor": "Eat", "relieves": "hunger"}],
        }
    )


def test_bounded_rule_by_hand():
    # Q = 0.5, r = 1, gamma = 0.5, max Q' = 0.5: TD = 0.75, Q_new = 0.5 + 0.5 * 0.75 * 0.5.
    assert q_update(0.5, 0.75, alpha=0.5, bounded=True) == pytest.approx(0.6875)
    assert q_update(0.5, 0.75, alpha=0.5, bounded=False) == pytest.approx(0.875)
    assert q_update(0.9, 1.0, alpha=1.0, bounded=False) == 1.0  # clipped


@pytest.mark.parametrize("discount", [0.5, 0.9])
def test_bounded_rule_stays_in_unit_interval(discount):
    grid = np.linspace(0.0, 1.0, 21)
    for q, r, q_next in itertools.product(grid, grid, grid):
        td = r + discount * q_next - q
        new = q + 0.5 * td * (1.0 - q)  # the raw rule, before the guard clip
        assert -1e-12 <= new <= 1.0 + 1e-12
        assert new == pytest.approx(q_update(q, td, alpha=0.5, bounded=True))


def test_state_encoding_and_reward():
    sc = chain_scenario(3, mode="graded")
    obs = World(sc).reset(rng=np.random.default_rng(0))
    x = state_vector(obs)
    raw = list(obs.availability) + list(obs.pains)  # third level's resource not yet visible
    assert x == pytest.approx(raw + [1 - v for v in raw])
    after = World(sc)
    after.reset(rng=np.random.default_rng(0))
    nxt = after.step(0)
    assert reward(obs, nxt, "level") == pytest.approx(1 - nxt.pain)
    assert reward(obs, nxt, "change") == pytest.approx(0.5 + 0.5 * (obs.pain - nxt.pain))


@pytest.mark.slow
def test_learns_eat_when_hungry_near_the_oracle():
    sc = eat_when_hungry()
    tails = {s: run(sc, "falcon", seed=s).record["tail_pain"] for s in range(1, 6)}
    oracle = run(sc, "oracle", seed=1).record["tail_pain"]
    rand = run(sc, "random", seed=1).record["tail_pain"]
    # With the reference defaults some seeds lock into eating only at a high pain (the Q box
    # read at its lower end cannot rise again); the majority reach the oracle (docs/td-falcon.md).
    good = [s for s, t in tails.items() if t <= 1.5 * oracle]
    assert len(good) >= 3, tails
    assert float(np.median(list(tails.values()))) <= 1.5 * oracle
    assert max(tails.values()) < 2 * rand


@pytest.mark.slow
def test_unbounded_option_learns_eat_when_hungry_on_every_seed():
    sc = eat_when_hungry()
    oracle = run(sc, "oracle", seed=1).record["tail_pain"]
    agent = FalconParams(bounded=False)
    for s in range(1, 6):
        assert run(sc, TDFalconAgent(agent), seed=s).record["tail_pain"] <= 1.5 * oracle


def test_same_seed_same_run():
    sc = chain_scenario(6, steps=800)
    a, b = [], []
    r1 = run(sc, "falcon", seed=3, emit=a.append, keep_pain=True)
    r2 = run(sc, "falcon", seed=3, emit=b.append, keep_pain=True)
    assert np.array_equal(r1.pain, r2.pain)
    assert [e.to_dict() for e in a] == [e.to_dict() for e in b]


def test_events_report_decision_and_learning():
    sc = chain_scenario(6, steps=300)
    events = []
    res = run(sc, "falcon", seed=2, emit=events.append)
    assert len(events) == 300
    kinds = {e.learned[0].detail for e in events}
    assert "created" in kinds and kinds <= {"created", "updated", "overwritten", "replaced"}
    assert {e.reason for e in events} == {"explore", "exploit"}
    for e in events:
        assert e.agent == "falcon" and e.td_error is not None
        assert 1 <= len(e.q_values) <= 5
        assert all(0.0 <= q <= 1.0 for _, q in e.q_values)
        assert e.learned[0].subject == f"category {int(e.learned[0].value)}"
        assert 0.0 <= e.extra["q_new"] <= 1.0
    assert events[-1].categories == res.agent.net.n
    created = sum(e.learned[0].detail == "created" for e in events)
    assert created == res.agent.net.n


def test_exploit_picks_the_best_visible_q():
    sc = chain_scenario(6, steps=400)
    events = []
    run(sc, "falcon", seed=5, emit=events.append)
    for e in events:
        if e.reason == "exploit":
            best = max(q for _, q in e.q_values)
            assert dict(e.q_values).get(e.action) == best


def test_graded_world_grows_the_action_space_without_restart():
    sc = chain_scenario(6, steps=2600)
    seen: list[tuple[int, int]] = []
    agent = TDFalconAgent()
    res = run(sc, agent, seed=1, emit=lambda e: seen.append((e.step, e.categories)))
    counts = [c for _, c in seen]
    assert counts == sorted(counts)  # never reset: categories only accumulate
    assert res.agent.net.action_dim == 36
    late = {int(a) for a in res.agent.net.acts[: res.agent.net.n]}
    first_stage = set(World(sc).rules.stages[0].actions)
    assert late - first_stage  # actions that appeared later were learned into the same net


@pytest.mark.parametrize(
    "params",
    [
        {"rule": "sarsa"},
        {"bounded": False},
        {"direct_access": True},
        {"beta": 0.5},
        {"reward": "change", "discount": 0.9},
        {"performance_vigilance": (0.5, 0.0, 0.2)},
        {"capacity": 3, "initial_capacity": 2},
    ],
)
def test_options_run_and_stay_valid(params):
    sc = chain_scenario(6, steps=600)
    events = []
    res = run(sc, TDFalconAgent(FalconParams(**params)), seed=4, emit=events.append)
    assert all(0.0 <= e.extra["q_new"] <= 1.0 for e in events)
    assert res.agent.net.n <= params.get("capacity", 9999)
    if "capacity" in params:
        assert any(e.learned[0].detail == "replaced" for e in events)


def test_parameters_come_from_the_scenario_block():
    p = agent_params("falcon", {"discount": 0.9, "vigilance": [0.3, 0.2, 0.5]})
    assert p.discount == 0.9 and p.vigilance == (0.3, 0.2, 0.5)
    with pytest.raises(ValidationError):
        agent_params("falcon", {"gama": 0.9})
    with pytest.raises(ValidationError):
        agent_params("falcon", {"beta": 0.0})
    sc = chain_scenario(6, steps=50).model_copy(update={"agents": {"falcon": {"epsilon": 0.0}}})
    res = run(sc, "falcon", seed=1)
    assert res.agent.params.epsilon == 0.0
    agent = make_agent("falcon", rules=World(sc).rules)
    assert isinstance(agent, TDFalconAgent) and agent.params == FalconParams()


def test_epsilon_falls_to_its_floor_at_half_the_run():
    agent = TDFalconAgent()
    sc = chain_scenario(6, steps=1200)
    run(sc, agent, seed=1)
    assert agent.steps == 1200 and agent.epsilon == 0.005
    agent.steps = 300  # a quarter of the run: half way from 0.5 to 0.005
    assert agent.epsilon == pytest.approx(0.5 - 0.495 / 2)
    agent.steps = 600
    assert agent.epsilon == pytest.approx(0.005)


def test_preset_cogarch_01_decays_per_step():
    agent = TDFalconAgent(FalconParams(preset="cogarch-0.1"))
    run(chain_scenario(6, steps=1200), agent, seed=1)
    agent.steps = 100
    assert agent.epsilon == pytest.approx(0.5 - 0.05)
    agent.steps = 990
    assert agent.epsilon == pytest.approx(0.005)


def test_presets_and_explicit_fields():
    new, old = FalconParams(), FalconParams(preset="cogarch-0.1")
    assert (new.target, new.discount, new.epsilon_decay, new.explore_fraction) == (
        "scaled", 0.9, None, 0.5)
    assert (old.target, old.discount, old.epsilon_decay) == ("unscaled", 0.5, 0.0005)
    mixed = agent_params("falcon", {"preset": "cogarch-0.1", "discount": 0.9})
    assert mixed.discount == 0.9 and mixed.target == "unscaled"  # explicit fields win
    with pytest.raises(ValidationError, match="preset"):
        agent_params("falcon", {"preset": "cogarch-9"})


def test_td_targets_by_hand():
    # r = 0.8, max Q' = 0.6, gamma = 0.9
    assert td_target(0.8, 0.6, discount=0.9, target="scaled") == pytest.approx(0.08 + 0.54)
    assert td_target(0.8, 0.6, discount=0.9, target="immediate") == pytest.approx(0.8)
    assert td_target(0.8, 0.6, discount=0.9, target="unscaled") == pytest.approx(1.34)
    grid = np.linspace(0.0, 1.0, 11)
    for r, q_next in itertools.product(grid, grid):
        assert 0.0 <= td_target(r, q_next, discount=0.9, target="scaled") <= 1.0


def test_first_step_by_hand():
    # One level, one action (Eat@Food); hunger 0 -> 0.02 after the step, so r = 0.98.
    # The empty network reads Q = 0.5 everywhere: target 0.1 * 0.98 + 0.9 * 0.5 = 0.548,
    # TD = 0.048, Q_new = 0.5 + 0.5 * 0.048 * (1 - 0.5) = 0.512.
    events = []
    run(chain_scenario(1, mode="normal", steps=1), "falcon", seed=1, emit=events.append)
    (e,) = events
    assert e.extra["reward"] == pytest.approx(0.98)
    assert e.td_error == pytest.approx(0.048)
    assert e.extra["q_new"] == pytest.approx(0.512)
    old = []
    run(chain_scenario(1, mode="normal", steps=1), TDFalconAgent(FalconParams(
        preset="cogarch-0.1")), seed=1, emit=old.append)
    # cogarch 0.1: TD = 0.98 + 0.5 * 0.5 - 0.5 = 0.73, Q_new = 0.5 + 0.5 * 0.73 * 0.5 = 0.6825
    assert old[0].td_error == pytest.approx(0.73)
    assert old[0].extra["q_new"] == pytest.approx(0.6825)
