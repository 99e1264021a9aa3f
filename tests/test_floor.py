"""The exact floor: value iteration on the true model, checked against the world and by hand."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.paper.optimum import FloorError, FloorPolicyAgent, build_model, exact_floor, rate_bound
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from tests.conftest import make_scenario


def test_one_level_floor_is_the_rate():
    # Eating needs nothing: eat every step, and pain after each step is exactly the rate.
    floor = exact_floor(chain_scenario(1))
    assert floor.gain == pytest.approx(0.02, abs=1e-9)
    assert floor.lower == pytest.approx(0.02, abs=1e-9)


def test_bounds_bracket_and_agree_on_small_chains():
    for n, expected in [(2, 0.0283111), (3, 0.0318702)]:
        floor = exact_floor(chain_scenario(n), max_used=6)
        assert floor.lower <= floor.gain + 1e-12
        assert floor.is_exact()
        assert floor.gain == pytest.approx(expected, abs=2e-7)
        assert floor.gain > rate_bound(chain_scenario(n)) == pytest.approx(0.02)


def test_more_levels_never_lower_the_floor():
    gains = [exact_floor(chain_scenario(n), max_used=6).gain for n in (1, 2, 3)]
    assert gains == sorted(gains)


def test_the_optimal_policy_achieves_its_gain_in_the_real_world():
    floor = exact_floor(chain_scenario(2), max_used=8)
    sc = chain_scenario(2, mode="normal", steps=60_000)
    runs = [run(sc, FloorPolicyAgent(floor), seed=s, keep_pain=True) for s in (1, 2)]
    tails = [r.pain[5_000:].mean() for r in runs if r.pain is not None]
    assert np.mean(tails) == pytest.approx(floor.gain, rel=0.01)


def test_no_agent_beats_the_floor():
    floor = exact_floor(chain_scenario(3), max_used=6)
    sc = chain_scenario(3, mode="normal", steps=20_000)
    for agent in ("oracle", "ml"):
        assert run(sc, agent, seed=3).record["tail_pain"] >= floor.lower * 0.98


def test_the_upper_model_never_uses_a_resource_at_the_bound():
    m = build_model(chain_scenario(3), max_used=4, variant="upper")
    eat = m.action_labels.index("Eat@Food")
    k_food = np.array([m.state_of((0.1,), (k, 0)) for k in range(5)])
    assert m.allowed[eat, k_food].tolist() == [True, True, True, True, False]
    low = build_model(chain_scenario(3), max_used=4, variant="lower")
    assert low.allowed.all()


def test_worlds_not_in_whole_units_are_refused():
    odd = make_scenario(pains={"hunger": {"rate": 0.3, "max": 1.0}})
    with pytest.raises(FloorError, match="whole number"):
        exact_floor(odd)
    with pytest.raises(FloorError, match="states"):
        exact_floor(chain_scenario(8), max_used=8)
