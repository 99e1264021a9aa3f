"""The ML agent learns worlds that are not chains: the scenarios shipped in scenarios/."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.concepts.evaluation import coverage
from cogarch.run.loop import run
from cogarch.scenario import load_scenario
from cogarch.world import World

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.mark.parametrize("mode", ["normal", "graded"])
@pytest.mark.parametrize("name", ["household", "two-pains"])
def test_ml_learns_every_rule_and_approaches_the_oracle(name, mode):
    sc = load_scenario(SCENARIOS / f"{name}.yaml")
    for seed in (1, 2):
        oracle = run(sc, "oracle", mode=mode, steps=6000, seed=seed)
        for agent in ("ml@paper", "ml@extended"):
            ml = run(sc, agent, mode=mode, steps=6000, seed=seed)
            assert ml.record["learned_all_at"] is not None
            assert coverage(ml.graph, ml.world.rules).complete
            if agent == "ml@extended":
                assert ml.record["tail_pain"] <= 1.5 * oracle.record["tail_pain"] + 0.02
            else:  # the paper's agent lets each pain climb to its threshold before it acts
                assert ml.record["tail_pain"] < ml.record["threshold"]
                assert ml.record["converged_at"] is not None


def test_distractors_stay_out_of_the_graph():
    sc = load_scenario(SCENARIOS / "household.yaml")
    g = run(sc, "ml", mode="normal", steps=4000, seed=3).graph
    assert not any(n.endswith(("@Rock", "@Cloud")) or n.startswith("goal:Kick@") for n in g)
    assert coverage(g, World(sc).rules).extra == ()


def _rules(sc):  # noqa: N802 - reads like the type it returns
    from cogarch.world import World

    return World(sc).rules
