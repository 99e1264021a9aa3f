"""ML motivation: winner-take-all with thresholds, abstract pain values, curiosity and boredom."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from cogarch.agents.ml import MLParams
from cogarch.agents.ml.motivation import NO_WINNER, Motivation
from ml_helpers import Driver, chain, scenario


def _motivation(*, biases: dict[int, float] | None = None, **params) -> Motivation:
    """Motivation over a stand-in memory whose abstract pains (resource -> bias) are given."""
    biases = biases or {}
    memory = SimpleNamespace(
        abstract_order=list(biases),
        abstract_nodes=[{"bias": biases[c]} if c in biases else None for c in range(2)],
    )
    return Motivation(thresholds=[0.2, 0.3], memory=memory, params=MLParams(**params))


def test_the_strongest_pain_above_its_threshold_wins():
    m = _motivation()
    assert m.winner([0.5, 0.4], [1.0, 1.0]) == 0
    assert m.winner([0.25, 0.4], [1.0, 1.0]) == 1
    assert m.winner([0.5, 0.5], [1.0, 1.0]) == 0  # ties: the earlier
    assert m.winner([0.19, 0.6], [1.0, 1.0]) == 1
    assert m.winner([0.19, 0.29], [1.0, 1.0]) == NO_WINNER  # all below: curiosity


def test_abstract_pains_compete_with_value_bias_times_lack():
    m = _motivation(abstract_threshold=0.3, biases={1: 0.8})
    assert m.abstract == [1] and m.bias(0) == 0.0
    assert m.abstract_value(1, [1.0, 0.25]) == 0.8 * 0.75
    assert m.winner([0.5, 0.0], [1.0, 0.25]) == 2 + 1  # 0.6 beats hunger's 0.5
    assert m.winner([0.7, 0.0], [1.0, 0.25]) == 0
    assert m.winner([0.1, 0.0], [1.0, 0.7]) == NO_WINNER  # 0.24 is below its threshold
    assert m.winner([0.1, 0.0], [1.0, 1.0]) == NO_WINNER  # a full (or unseen) resource: no pain
    assert m.winner([0.1, 0.0], [0.0, 0.0]) == 3  # resource 0 has no abstract pain


def test_bias_is_bounded_and_monotone():
    m = _motivation(bias_max=0.9, bias_scale=2.0, difficulty_weight=0.5)
    values = [m.bias_of(i, 0) for i in range(1, 6)] + [m.bias_of(5, d) for d in range(1, 6)]
    assert values == sorted(values) and len(set(values)) == len(values)
    assert 0 < values[0] and values[-1] < 0.9
    assert m.bias_of(0, 2) == m.bias_of(1, 0)  # difficulty_weight 0.5: two failures, one use


def test_below_threshold_the_agent_is_curious_and_tries_untried_pairs_first():
    rules = chain(3)
    d = Driver(scenario(rules, pains={"hunger": {"rate": 0.001, "threshold": 0.5}}))
    events = d.run(9)  # 3 sensors x 3 motors: one pass
    assert {e.reason for e in events} == {"curious"}
    assert all(e.winner is None and e.plan == () for e in events)
    assert len({e.action for e in events}) == 9


def test_curiosity_is_bored_after_passes_that_teach_nothing_and_a_new_stage_renews_it():
    rules = chain(3)
    sc = scenario(rules, pains={"hunger": {"rate": 0.0, "threshold": 0.5}},
                  environment={"mode": "graded",
                               "stages": [{"at": 0, "add": ["Food", "Shop"]},
                                          {"at": 200, "add": ["Office"]}]})
    d = Driver(sc, MLParams(boredom_passes=2), mode="graded")
    events = d.run(200)
    reasons = [e.reason for e in events]
    last_curious = max(i for i, r in enumerate(reasons) if r == "curious")
    assert last_curious < 60  # a few passes over 4 pairs, then bored
    assert "curious" not in reasons[last_curious + 1:]
    later = d.run(20)
    assert later[0].reason == "curious"  # the new stage renewed curiosity


def test_no_curiosity_when_boredom_passes_is_zero():
    d = Driver(scenario(chain(2), pains={"hunger": {"rate": 0.0, "threshold": 0.5}}),
               MLParams(boredom_passes=0))
    assert "curious" not in {e.reason for e in d.run(30)}


@pytest.mark.parametrize("preset, bound", [("paper", 0.4), ("extended", 0.2)])
def test_two_primitive_pains_each_win_and_both_are_served(preset, bound):
    # The paper's agent serves a pain only above its threshold, so the sum stays below the sum
    # of the thresholds (0.4); the extended one also serves pains below it.
    rules = [
        {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
        {"sensor": "Well", "motor": "Drink", "relieves": "thirst"},
        {"sensor": "Shop", "motor": "Buy", "restores": "food", "amount": 2.0},
    ]
    pains = {"hunger": {"rate": 0.04, "threshold": 0.2}, "thirst": {"rate": 0.03, "threshold": 0.2}}
    d = Driver(scenario(rules, pains=pains), MLParams(preset=preset))
    events = d.run(3000)
    tail = events[2000:]
    winners = {e.winner for e in tail if e.reason == "planned"}
    assert {"pain:hunger", "pain:thirst"} <= winners
    for e in tail:
        if e.winner in ("pain:hunger", "pain:thirst") and e.reason == "planned":
            readings = {p.name: p.value for p in e.pains if p.primitive}
            assert readings[e.winner] == max(readings.values())
    mean = sum(sum(p.value for p in e.pains if p.primitive) for e in tail) / len(tail)
    assert mean < bound


@pytest.mark.parametrize("preset", ["paper", "extended"])
@pytest.mark.parametrize("initial, serves", [(0.6, True), (0.5, True), (0.4999, False)])
def test_a_pain_drives_the_agent_from_its_threshold_on_and_not_below(preset, initial, serves):
    # The rule (docs/ml-agent.md): the winner is the largest pain at or above its threshold.
    # A pain that does not grow (rate 0) sits at its initial value: at 0.5 with threshold 0.5
    # the agent acts on it from the first step; a hair below, it is curious instead.
    from cogarch.concepts import pain_id

    d = Driver(scenario(chain(2), pains={"hunger": {"rate": 0.0, "threshold": 0.5,
                                                    "initial": initial}}),
               MLParams(preset=preset))
    first = d.step()
    if serves:
        assert first.reason != "curious" and first.winner == pain_id("hunger")
    else:
        assert first.reason == "curious" and first.winner is None
