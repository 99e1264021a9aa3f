"""The ML agent on a shipped chain at its full length, both presets, beside the oracle."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.paper.optimum import rate_bound
from cogarch.run.loop import run
from cogarch.scenario import load_scenario
from cogarch.world import World

SHIPPED = Path(__file__).resolve().parent.parent / "scenarios" / "paper-6.yaml"


@pytest.fixture(scope="module")
def shipped():
    sc = load_scenario(SHIPPED)
    oracle = run(sc, "oracle", seed=1).record
    return sc, oracle


@pytest.mark.parametrize("preset, within", [("extended", 1.1), ("paper", 2.5)])
def test_ml_learns_everything_after_the_last_stage_and_stays_near_the_oracle(
    shipped, preset, within
):
    sc, oracle = shipped
    assert sc.steps == 20_000 and sc.environment.mode == "graded"
    last_stage = World(sc).rules.stages[-1].at
    rec = run(sc.model_copy(update={"agents": {"ml": {"preset": preset}}}), "ml", seed=1).record
    assert rec["steps"] == 20_000
    assert last_stage < rec["learned_all_at"] < last_stage + 500
    assert rate_bound(sc) < oracle["tail_pain"] <= rec["tail_pain"] <= within * oracle["tail_pain"]
    assert rec["converged_at"] is not None  # below the threshold to the end
