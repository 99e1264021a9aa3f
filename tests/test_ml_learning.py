"""ML learning: edges from observed changes, weights, abstract pains level by level, biases."""

from __future__ import annotations

import math

import pytest

from cogarch.agents.ml import MLParams
from cogarch.world import Observation
from ml_helpers import Driver, chain, scenario


def test_observed_effects_create_edges_and_the_abstract_pain_once():
    d = Driver(scenario(chain(2)))
    d.do("Buy@Food")  # no rule: nothing learned, hunger grows
    assert d.graph.number_of_edges() == 0
    d.do("Eat@Food")  # relieves hunger, uses food
    g = d.graph
    assert g.edges["goal:Eat@Food", "pain:hunger"]["kind"] == "relieves"
    assert g.edges["goal:Eat@Food", "resource:food"]["kind"] == "consumes"
    assert g.edges["abstract:food", "resource:food"]["kind"] == "about"
    assert g.nodes["abstract:food"]["primitive"] is False
    d.do("Eat@Food")
    d.do("Eat@Food")
    assert d.learned("abstract_pain") == ["abstract:food"]


def test_a_consumption_that_reduced_no_pain_creates_no_abstract_pain():
    sc = scenario(chain(3))
    d = Driver(sc)
    d.do("Buy@Shop")  # food is full: nothing restored, money used -> no pain was reduced
    assert d.graph.edges["goal:Buy@Shop", "resource:money"]["kind"] == "consumes"
    assert "abstract:money" not in d.graph
    assert "abstract:food" not in d.graph


def test_abstract_pains_grow_level_by_level():
    d = Driver(scenario(chain(3)))
    d.do("Buy@Food")
    d.do("Eat@Food")  # hunger relieved using food -> abstract:food
    d.do("Buy@Shop")  # restores food (abstract:food falls) using money -> abstract:money
    assert d.learned("abstract_pain") == ["abstract:food", "abstract:money"]
    assert d.graph.edges["goal:Buy@Shop", "resource:food"]["kind"] == "restores"
    d.do("Work@Office")  # restores money, consumes nothing: no new abstract pain
    assert d.learned("abstract_pain") == ["abstract:food", "abstract:money"]
    assert d.graph.edges["goal:Work@Office", "resource:money"]["kind"] == "restores"


def test_success_strengthens_and_failure_weakens_without_erasing():
    p = MLParams(initial_weight=0.5, eta=0.2, eta_failure=0.1, min_weight=0.05)
    d = Driver(scenario(chain(2)), p)
    d.do("Buy@Food")
    d.do("Eat@Food")
    w = d.graph.edges["goal:Eat@Food", "pain:hunger"]
    assert w["weight"] == pytest.approx(0.5)
    d.do("Eat@Food")  # food is found with f = exp(-1/4): force the outcome instead
    before = d.obs
    # A try that changed nothing: both known edges of Eat@Food were expected -> weakened.
    nothing = Observation(before.step + 1, before.pains, before.availability, before.visible,
                          d.action("Eat@Food"))
    weight = w["weight"]
    d.agent.learn(before, d.action("Eat@Food"), nothing)
    assert w["weight"] == pytest.approx(weight * 0.9)
    for _ in range(200):
        d.agent.learn(before, d.action("Eat@Food"), nothing)
    assert w["weight"] == pytest.approx(0.05)  # the floor: the edge is never erased
    assert d.graph.has_edge("goal:Eat@Food", "resource:food")
    assert w["tries"] > w["successes"] > 0


def test_an_effect_that_could_not_show_is_no_failure():
    d = Driver(scenario(chain(2)))
    d.do("Buy@Food")
    d.do("Eat@Food")
    d.do("Buy@Shop")  # restores food: edge learned
    e = d.graph.edges["goal:Buy@Shop", "resource:food"]
    weight, tries = e["weight"], e["tries"]
    d.do("Buy@Shop")  # food is full now: restoring cannot show, so nothing is weakened
    assert (e["weight"], e["tries"]) == (weight, tries)


def test_bias_grows_with_importance_and_difficulty():
    p = MLParams(bias_max=1.0, bias_scale=5.0, difficulty_weight=1.0)
    d = Driver(scenario(chain(2)), p)
    d.do("Buy@Food")
    d.do("Eat@Food")
    node = d.graph.nodes["abstract:food"]
    assert node["importance"] == 1
    assert node["bias"] == pytest.approx(1 - math.exp(-1 / 5))
    before = d.obs
    nothing = Observation(before.step + 1, before.pains, before.availability, before.visible,
                          d.action("Eat@Food"))
    d.agent.learn(before, d.action("Eat@Food"), nothing)  # failed to get food: difficulty
    assert node["difficulty"] == 1
    assert node["bias"] == pytest.approx(1 - math.exp(-2 / 5))
    biases = [x.value for ev in d.events for x in ev.learned if x.kind == "bias"]
    assert biases == sorted(biases) and all(0 < b < 1 for b in biases)


def test_a_resource_consumed_by_two_rules_gets_one_abstract_pain_and_both_edges():
    rules = [
        {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
        {"sensor": "Soup", "motor": "Drink", "relieves": "thirst", "consumes": "food"},
        {"sensor": "Shop", "motor": "Buy", "restores": "food", "amount": 2.0},
    ]
    pains = {"hunger": {"rate": 0.05, "threshold": 0.2}, "thirst": {"rate": 0.04, "threshold": 0.2}}
    d = Driver(scenario(rules, pains=pains))
    d.do("Buy@Food")
    d.do("Eat@Food")
    d.do("Drink@Soup")
    g = d.graph
    assert g.edges["goal:Eat@Food", "resource:food"]["kind"] == "consumes"
    assert g.edges["goal:Drink@Soup", "resource:food"]["kind"] == "consumes"
    assert g.edges["goal:Drink@Soup", "pain:thirst"]["kind"] == "relieves"
    assert d.learned("abstract_pain") == ["abstract:food"]
    assert g.nodes["abstract:food"]["importance"] == 2


def test_graph_revision_moves_exactly_when_the_graph_changes():
    d = Driver(scenario(chain(2)))
    r0 = d.agent.graph_revision
    d.do("Buy@Food")  # a pair that is no rule
    assert d.agent.graph_revision == r0
    d.do("Eat@Food")
    r1 = d.agent.graph_revision
    assert r1 > r0
    d.do("Buy@Food")
    assert d.agent.graph_revision == r1
