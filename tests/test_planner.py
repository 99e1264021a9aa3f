"""Backward planning: plan_backward on networkx graphs, GoalIndex agreeing with it, the oracle."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.concepts import add_edge, new_graph
from cogarch.concepts.evaluation import truth_graph
from cogarch.deliberation import GoalIndex, plan_backward
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World


@pytest.fixture
def chain6():
    return truth_graph(World(chain_scenario(6)).rules)


def _avail(**f):
    return {f"resource:{k}": v for k, v in f.items()}


def test_plan_descends_through_scarce_inputs(chain6):
    plan = plan_backward(chain6, "pain:hunger", availability=_avail(food=0.1, money=0.2, limit=0.3),
                         can_do=lambda g: True)
    assert plan.chain == ("pain:hunger", "goal:Eat@Food", "goal:Buy@Grocery",
                          "goal:Withdraw@Bank", "goal:Work@Office")
    assert plan.action == "goal:Work@Office"
    plan = plan_backward(chain6, "pain:hunger", availability=_avail(food=0.9),
                         can_do=lambda g: True)
    assert plan.chain == ("pain:hunger", "goal:Eat@Food")


def test_plan_stops_at_what_cannot_be_done_and_plans_for_abstract_pains(chain6):
    plan = plan_backward(chain6, "pain:hunger", availability=_avail(food=0.1, money=0.1),
                         can_do=lambda g: g != "goal:Withdraw@Bank")
    assert plan.action == "goal:Buy@Grocery"
    plan = plan_backward(chain6, "abstract:money", availability=_avail(money=0.6),
                         can_do=lambda g: True)
    assert plan.chain == ("abstract:money", "goal:Withdraw@Bank")
    assert plan_backward(chain6, "pain:hunger", availability={}, can_do=lambda g: False) is None


def test_alternatives_are_chosen_by_weight_times_availability():
    g = new_graph()
    add_edge(g, "goal:Buy@Shop", "resource:food", "restores", weight=0.9)
    add_edge(g, "goal:Buy@Shop", "resource:money", "consumes", weight=0.9)
    add_edge(g, "goal:Pick@Tree", "resource:food", "restores", weight=0.5)
    kw = dict(can_do=lambda g: True)
    assert plan_backward(g, "resource:food", availability=_avail(money=0.8), **kw).action == \
        "goal:Buy@Shop"
    assert plan_backward(g, "resource:food", availability=_avail(money=0.3), **kw).action == \
        "goal:Pick@Tree"


def _random_graph(rng, n_pains, n_res, n_goals):
    g = new_graph()
    pains = [f"pain:p{i}" for i in range(n_pains)]
    res = [f"resource:r{i}" for i in range(n_res)]
    goals = [f"goal:M{i}@S{i}" for i in range(n_goals)]
    for goal in goals:
        for _ in range(int(rng.integers(1, 3))):
            t = (pains + res)[int(rng.integers(n_pains + n_res))]
            add_edge(g, goal, t, "relieves" if t.startswith("pain") else "restores",
                     weight=float(rng.choice([0.25, 0.5, 0.75, 1.0])))
        c = res[int(rng.integers(n_res))]
        if rng.random() < 0.7 and not g.has_edge(goal, c):
            add_edge(g, goal, c, "consumes", weight=1.0)
    return g, pains, res, goals


def test_the_index_planner_agrees_with_plan_backward():
    rng = np.random.default_rng(0)
    for _ in range(300):
        n_p, n_r, n_g = int(rng.integers(1, 3)), int(rng.integers(1, 6)), int(rng.integers(1, 9))
        g, pains, res, goals = _random_graph(rng, n_p, n_r, n_g)
        targets = pains + res
        index = GoalIndex(n_pains=n_p, goal_ranks=np.argsort(np.argsort(goals)).tolist(),
                          resource_ranks=np.argsort(np.argsort(res)).tolist())
        for a, goal in enumerate(goals):
            for v, data in g.succ[goal].items():
                if data["kind"] == "consumes":
                    index.add_consumes(a, res.index(v))
                else:
                    index.add_serves(a, targets.index(v), data)
        avail = [float(rng.choice([0.1, 0.3, 0.5, 0.9, 1.0])) for _ in res]
        can = [bool(rng.random() < 0.8) for _ in goals]
        for t, target in enumerate(targets):
            if target not in g:
                continue
            doable = {goal for goal, ok in zip(goals, can, strict=True) if ok}
            ref = plan_backward(g, target, availability=dict(zip(res, avail, strict=True)),
                                can_do=doable.__contains__, scarce=0.5)
            got = index.plan(t, availability=avail, can_do=can, scarce=0.5)
            assert [goals[a] for a in got] == ([] if ref is None else list(ref.goals))


def test_the_oracle_still_plans_and_keeps_pain_low():
    r = run(chain_scenario(6, mode="normal", steps=2000), "oracle", seed=1)
    assert r.record["tail_pain"] < 0.1
