"""World semantics, one rule of reference section 2 at a time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World
from tests.conftest import make_scenario

EAT, BUY = 0, 3  # Eat@Food = 0 * 2 + 0; Buy@Shop = 1 * 2 + 1


def fresh(scenario, seed: int = 0):
    world = World(scenario)
    return world, world.reset(rng=np.random.default_rng(seed))


def test_pair_ids_follow_the_paper():
    rules = World(chain_scenario(6)).rules
    assert [r.action for r in rules.rules] == [0, 7, 14, 21, 28, 35]
    assert rules.label(7) == "Buy@Grocery"


def test_availability_is_exp_of_minus_k_over_tau():
    _world, obs = fresh(make_scenario(resources={"food": {"tau": 2.0, "initial_used": 3}}))
    assert obs.availability == (pytest.approx(math.exp(-3 / 2.0)),)


def test_successful_consumption_uses_one_unit_and_relieves():
    world, _obs = fresh(make_scenario(pains={"hunger": {"rate": 0.1, "initial": 0.5}}))
    after = world.step(EAT)  # f = 1 at k = 0: always succeeds
    assert after.availability == (pytest.approx(math.exp(-1 / 2.0)),)
    assert after.pains == (pytest.approx(0.1),)  # relieved to 0, then grew by the rate
    assert after.relieved == ((0, pytest.approx(0.5)),)
    assert after.changed == ((0, pytest.approx(math.exp(-0.5) - 1.0)),)


def test_success_probability_is_the_availability():
    sc = make_scenario(
        resources={"food": {"tau": 1.0, "initial_used": 1}},  # f = e^-1
        pains={"hunger": {"rate": 0.1, "initial": 0.5}},
    )
    world = World(sc)
    rng = np.random.default_rng(7)
    wins = 0
    trials = 4000
    for _ in range(trials):
        world.reset(rng=rng)
        wins += bool(world.step(EAT).relieved)
    assert wins / trials == pytest.approx(math.exp(-1), abs=0.025)


def test_failed_consumption_changes_nothing():
    sc = make_scenario(
        resources={"food": {"tau": 0.01, "initial_used": 5}},  # f ~ 0: never found
        pains={"hunger": {"rate": 0.1, "initial": 0.5}},
    )
    world, _obs = fresh(sc)
    after = world.step(EAT)
    assert after.relieved == () and after.changed == ()
    assert after.pains == (pytest.approx(0.6),)


def test_restoration_default_is_full_and_amount_is_partial_and_floor_zero():
    full = make_scenario(resources={"food": {"tau": 2.0, "initial_used": 3}})
    world, _ = fresh(full)
    assert world.step(BUY).availability == (1.0,)
    rules = [
        {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
        {"sensor": "Shop", "motor": "Buy", "restores": "food", "amount": 2},
    ]
    partial = make_scenario(resources={"food": {"tau": 2.0, "initial_used": 3}}, rules=rules)
    world, _ = fresh(partial)
    assert world.step(BUY).availability == (pytest.approx(math.exp(-1 / 2.0)),)
    assert world.step(BUY).availability == (1.0,)  # k = max(0, 1 - 2)


def test_relief_amount_and_growth_cap():
    rules = [
        {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "amount": 0.3},
        {"sensor": "Shop", "motor": "Buy", "restores": "food"},
    ]
    sc = make_scenario(rules=rules, pains={"hunger": {"rate": 0.25, "max": 0.9, "initial": 0.8}})
    world, _ = fresh(sc)
    assert world.step(EAT).pains == (pytest.approx(0.75),)  # 0.8 - 0.3 + 0.25
    assert world.step(2).pains == (pytest.approx(0.9),)  # Buy@Food is no rule; capped at max


def test_pairs_that_are_no_rule_do_nothing():
    world, obs = fresh(make_scenario())
    after = world.step(1)  # Buy@Food
    assert after.relieved == () and after.changed == ()
    assert after.availability == obs.availability


def test_several_primitive_pains_grow_and_sum():
    sc = make_scenario(
        sensors=["Food", "Shop", "Well"],
        motors=["Eat", "Buy", "Drink"],
        pains={"hunger": {"rate": 0.1}, "thirst": {"rate": 0.2}},
        rules=[
            {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
            {"sensor": "Shop", "motor": "Buy", "restores": "food"},
            {"sensor": "Well", "motor": "Drink", "relieves": "thirst"},
        ],
    )
    world, _ = fresh(sc)
    after = world.step(8)  # Drink@Well
    assert after.pains == (pytest.approx(0.1), pytest.approx(0.2))
    assert after.pain == pytest.approx(0.3)
    assert after.relieved == ()  # thirst was 0: nothing to relieve


def test_graded_default_stages_follow_the_chain():
    world = World(chain_scenario(6, mode="graded"))
    stages = world.rules.stages
    assert [s.at for s in stages] == [0, 500, 1000, 1500, 2000]
    assert {world.rules.sensors[i] for i in stages[0].sensors} == {"Food", "Grocery"}
    assert stages[0].actions == (0, 1, 6, 7)  # Eat/Buy on Food/Grocery
    assert {world.rules.resources[i] for i in stages[0].resources} == {"food"}
    assert len(stages[-1].actions) == 36


def test_invisible_pairs_do_nothing_and_plentiful_resources_are_free():
    world, obs = fresh(chain_scenario(6, mode="graded"))
    withdraw = world.rules.action("Bank", "Withdraw")
    assert not obs.visible.mask[withdraw]
    money = world.rules.resources.index("money")
    for _ in range(30):  # Buy@Grocery uses money, which is not introduced yet
        after = world.step(7)
    assert after.availability[money] == 0.0  # hidden
    assert world.step(withdraw).changed == ()
    for _ in range(500 - 31):
        after = world.step(7)
    assert after.step == 500 and after.visible.mask[withdraw]
    assert after.availability[money] == 1.0  # introduced unused: k stayed 0


def test_explicit_stages_with_motors_and_leftovers():
    sc = make_scenario(
        sensors=["Food", "Shop", "Rock"],
        motors=["Eat", "Buy", "Kick"],
        environment={"mode": "graded", "stages": [{"at": 0, "add": ["Food", "Kick"]},
                                                  {"at": 10, "add": ["Shop"]}]},
    )
    world = World(sc)
    first, last = world.rules.stages
    names = world.rules.sensors, world.rules.motors
    assert {names[0][i] for i in first.sensors} == {"Food"}
    assert {names[1][i] for i in first.motors} == {"Eat", "Kick"}
    assert first.resources == frozenset()  # food's restorer Buy@Shop is not visible yet
    assert len(last.actions) == 9  # Rock (in no stage) appears with the last stage


def test_mode_override_makes_everything_visible():
    world = World(chain_scenario(6, mode="graded"), mode="normal")
    assert len(world.rules.stages) == 1 and len(world.rules.stages[0].actions) == 36


def test_step_rejects_out_of_range_actions_and_unreset_world(tiny):
    world = World(tiny)
    with pytest.raises(RuntimeError):
        world.step(0)
    world.reset(rng=np.random.default_rng(0))
    with pytest.raises(ValueError):
        world.step(4)


def test_same_seed_same_trajectory():
    sc = chain_scenario(6)
    runs = []
    for _ in range(2):
        world = World(sc)
        rng = np.random.default_rng(3)
        world.reset(rng=rng)
        runs.append([world.step(a % 36) for a in range(0, 3000, 7)])
    assert runs[0] == runs[1]


def test_restoring_a_full_resource_changes_nothing():
    rules = [
        {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
        {"sensor": "Shop", "motor": "Buy", "restores": "food", "amount": 2},
    ]
    for sc in (make_scenario(), make_scenario(rules=rules)):
        world, obs = fresh(sc)
        after = world.step(BUY)  # food is full (k = 0)
        assert after.changed == () and after.relieved == ()
        assert after.availability == obs.availability == (1.0,)
        eaten = world.step(EAT)  # k is still 0: the next meal uses the first unit
        assert eaten.changed == ((0, pytest.approx(math.exp(-1 / 2.0) - 1.0)),)


@pytest.mark.parametrize("rate, steps", [(0.01, 20), (0.1, 2), (0.02, 10), (0.05, 4)])
def test_a_pain_reaches_its_threshold_after_exactly_threshold_over_rate_steps(rate, steps):
    """Summed as floats, 20 x 0.01 is 0.19999999999999998 < 0.2 (and 3 x 0.1 > 0.3): the world
    keeps pains on a decimal grid, so the crossing happens at the step the numbers say."""
    sc = make_scenario(pains={"hunger": {"rate": rate, "threshold": 0.2}})
    world = World(sc)
    obs = world.reset(rng=np.random.default_rng(0))
    idle = next(a for a in range(world.rules.n_actions) if a not in world.rules.by_action)
    values = []
    for _ in range(steps):
        obs = world.step(idle)
        values.append(obs.pains[0])
    assert values[-1] == 0.2 and values[-1] >= sc.pains["hunger"].threshold
    assert all(v < 0.2 for v in values[:-1])


def test_relief_by_an_amount_lands_on_the_grid():
    sc = make_scenario(pains={"hunger": {"rate": 0.1, "threshold": 0.2, "initial": 0.7}},
                       rules=[{"sensor": "Food", "motor": "Eat", "relieves": "hunger",
                               "amount": 0.3}])
    world = World(sc)
    world.reset(rng=np.random.default_rng(0))
    eat = next(iter(world.rules.by_action))
    obs = world.step(eat)  # 0.7 - 0.3 = 0.39999999999999997 as floats, then + 0.1
    assert obs.pains[0] == 0.5


def test_a_rate_below_the_grid_is_refused():
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="expected 0 or at least 1e-09"):
        make_scenario(pains={"hunger": {"rate": 1e-12}})


def test_an_observation_compares_hashes_prints_and_pickles_as_a_dataclass_did():
    import pickle

    from cogarch.world import Observation

    w = World(chain_scenario(3))
    obs = w.reset(rng=np.random.default_rng(0))
    after = w.step(0)
    same = Observation(after.step, after.pains, after.availability, after.visible,
                       after.last_action, after.relieved, after.changed)
    assert same == after and hash(same) == hash(after) and same != obs
    assert pickle.loads(pickle.dumps(after)) == after
    assert repr(obs).startswith("Observation(step=0, pains=(") and "changed=()" in repr(obs)
    assert not hasattr(after, "__dict__")  # slots: no per-instance dict
    assert (obs.last_action, obs.relieved, obs.changed) == (None, (), ())
