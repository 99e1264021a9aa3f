"""``explore: context``: curious tries where an effect can show, and nothing else changed.

The option is off in both presets (the paper's passes); these tests check what it buys on small
worlds where the passes meet the right context too rarely, that it is deterministic, and that the
presets' own behaviour does not move when it exists.
"""

from __future__ import annotations

import numpy as np
import pytest
from ml_helpers import scenario

from cogarch.agents.ml import MLAgent, MLParams
from cogarch.agents.ml.context import ContextProbes
from cogarch.agents.ml.memory import ConceptMemory
from cogarch.concepts.evaluation import coverage
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World

DISTRACTORS = 10


def _trap(steps: int = 3_000):
    """Eat uses food, Buy restores food and uses money, Work restores money, among 10 distractor
    sensors and motors (169 pairs). Food and money run out after a couple of uses (tau 1), and
    hunger climbs back above its threshold in two steps: Work's effect shows only while money is
    used up, and a capped hunger that always wins keeps the passes' agent retrying a Buy that
    fails, with no curious step in which to try Work."""
    return scenario(
        [{"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
         {"sensor": "Shop", "motor": "Buy", "restores": "food", "amount": 2, "consumes": "money"},
         {"sensor": "Bank", "motor": "Work", "restores": "money", "amount": 2}],
        pains={"hunger": {"rate": 0.1, "threshold": 0.2}},
        resources={"food": 1.0, "money": 1.0},
        sensors=["Food", "Shop", "Bank"] + [f"S{i}" for i in range(DISTRACTORS)],
        motors=["Eat", "Buy", "Work"] + [f"M{i}" for i in range(DISTRACTORS)],
        steps=steps, environment={"mode": "normal"},
    )


@pytest.mark.parametrize("preset", ["paper", "extended"])
def test_a_restorer_that_shows_only_after_its_resource_was_used_is_found(preset):
    sc = _trap()
    for seed in (1, 2, 3):
        found = run(sc, MLAgent(MLParams(preset=preset, explore="context")), seed=seed)
        missed = run(sc, MLAgent(MLParams(preset=preset)), seed=seed)
        assert found.record["learned_all_at"] is not None
        assert found.record["learned_all_at"] < 1_000
        assert missed.record["learned_all_at"] is None  # not in 3,000 steps
        rules = World(sc).rules
        lost = {r.rule for r in coverage(missed.graph, rules).rules if r.status != "learned"}
        assert lost  # the passes' agent is still missing a rule at the end


def test_a_normal_chain_is_learned_several_times_sooner():
    sc = chain_scenario(24, mode="normal", steps=5_000)
    for seed in (1, 2, 3):
        context = run(sc, "ml@extended", seed=seed, overrides={"explore": "context"})
        passes = run(sc, "ml@extended", seed=seed)
        assert context.record["learned_all_at"] is not None
        assert context.record["learned_all_at"] < 2_500
        assert passes.record["learned_all_at"] is None  # 9,671 steps and more on these seeds


def test_a_graded_chain_is_learned_right_after_its_last_stage():
    # The stage's pairs of a sensor and a motor that appeared together go first, the known
    # goals are tried again for a newly introduced resource: each level is learned in the
    # first steps of its stage. The passes' agent needs thousands of steps more.
    sc = chain_scenario(30, mode="graded")
    last = 500 * 28  # two levels at step 0, one more every 500 steps
    context = run(sc, "ml@extended", seed=1, overrides={"explore": "context"}, steps=20_000)
    passes = run(sc, "ml@extended", seed=1, steps=20_000)
    assert context.record["learned_all_at"] is not None
    assert last <= context.record["learned_all_at"] < last + 50
    assert passes.record["learned_all_at"] is None or (
        passes.record["learned_all_at"] > last + 500
    )


def test_context_runs_are_deterministic():
    sc = chain_scenario(10, mode="graded", steps=6_000)
    a = run(sc, "ml@extended", seed=4, overrides={"explore": "context"}, keep_pain=True)
    b = run(sc, "ml@extended", seed=4, overrides={"explore": "context"}, keep_pain=True)
    assert np.array_equal(a.pain, b.pain)
    assert a.record == {**b.record, "elapsed_seconds": a.record["elapsed_seconds"],
                        "steps_per_second": a.record["steps_per_second"]}
    assert sorted(a.graph.edges(data=True)) == sorted(b.graph.edges(data=True))


@pytest.mark.parametrize("preset", ["paper", "extended"])
def test_the_presets_keep_the_papers_passes(preset):
    assert MLParams(preset=preset).explore == "passes"
    sc = chain_scenario(6, mode="graded", steps=4_000)
    default = run(sc, f"ml@{preset}", seed=2, keep_pain=True)
    explicit = run(sc, f"ml@{preset}", seed=2, overrides={"explore": "passes"},
                   keep_pain=True)
    assert np.array_equal(default.pain, explicit.pain)
    assert default.record["learned_all_at"] == explicit.record["learned_all_at"]


def test_probes_open_the_context_before_trying_the_consumer():
    # Known: Eat relieves hunger and uses food (abstract food exists); Buy uses money and is
    # known to restore food, but money has no abstract pain yet. With food full, Buy's use
    # cannot reduce a pain: the probe first eats (a unit of food), then buys.
    sc = _trap()
    world = World(sc)
    mem = ConceptMemory(world.knowledge())
    k = world.knowledge()
    eat, buy = k.action(0, 0), k.action(1, 1)
    n = mem.n_pains
    food, money = k.resources.index("food"), k.resources.index("money")
    mem.add_goal_edge(eat, 0, "relieves", weight=0.5, step=0)
    mem.add_goal_edge(eat, n + food, "consumes", weight=0.5, step=0)
    mem.add_abstract(food, step=0, importance=1, difficulty=0, bias=0.2)
    mem.add_goal_edge(buy, n + food, "restores", weight=0.5, step=1)
    mem.add_goal_edge(buy, n + money, "consumes", weight=0.5, step=1)
    probes = ContextProbes(mem)
    probes.on_stage(stage=object(), visible=[food, money], introduced=[])
    can_do = [True] * k.n_actions
    full = [1.0, 1.0]
    assert probes.next(pains=[0.0], availability=full, can_do=can_do) == eat
    used = [0.37, 1.0]
    assert probes.next(pains=[0.0], availability=used, can_do=can_do) == buy
