"""The calibration grid: worlds recalibrated as stated, the plan complete, cells from runs."""

from __future__ import annotations

import math

import pytest

from cogarch.paper import calibrations as cal
from cogarch.run.loop import run_spec
from cogarch.world import World


def test_a_calibration_sets_every_pain_and_uncapped_is_never_reached():
    capped = cal.world(6, cal.Calibration(cap=1.0, threshold=0.05, rate=0.002))
    (pain,) = capped.pains.values()
    assert (pain.max, pain.threshold, pain.rate) == (1.0, 0.05, 0.002)
    assert capped.name == "paper-6-cap1-t0p05-r0p002"
    free = cal.world(6, cal.Calibration(cap=None, threshold=0.2, rate=0.02))
    (pain,) = free.pains.values()
    assert pain.max > pain.initial + pain.rate * free.steps
    # A random run's pain passes 1 in the uncapped world, and never in the capped one.
    w = World(free, mode="graded")
    obs = w.reset(rng=__import__("numpy").random.default_rng(0))
    peak = 0.0
    for _ in range(200):
        obs = w.step(obs.visible.actions[-1])  # never Eat: pain only grows
        peak = max(peak, obs.pain)
    assert peak == pytest.approx(200 * 0.02)


def test_the_grid_is_every_combination_once():
    assert len(cal.GRID) == len(set(cal.GRID)) == 8
    assert {c.cap for c in cal.GRID} == {1.0, None}
    assert cal.DEFAULT in cal.GRID
    assert cal.paper_range(6) == (10, 250) and cal.paper_range(18) == (100, 1000)


def test_cells_name_the_best_rl_agent_and_its_ratios_from_the_runs():
    grid = (cal.DEFAULT,)
    tasks = cal.plan(levels=[2], calibrations=grid, rl_agents=["random", "q"],
                     seeds=[1, 2], steps=1500)
    assert len(tasks) == 1 * 1 * 4 * 2
    records = [{**run_spec(t).record, "seed_index": t.seed_index} for t in tasks]
    tails = {a: sum(r["tail_pain"] for r in records if r["agent"] == a) / 2
             for a in ("random", "q", "ml@paper")}
    # The best RL agent is the one of lowest tuning-seed value, whatever the evaluation seeds
    # say: rank the evaluation seeds' loser first.
    worse, better = sorted(("random", "q"), key=lambda a: (-tails[a], a))
    assert tails[worse] > tails[better]
    ranking = {(worse, 2): 0.1, (better, 2): 0.2}
    (cell,) = cal.cells(records, levels=[2], calibrations=grid, rl_agents=["random", "q"],
                        ranking=ranking)
    assert cell.best_rl == worse
    (cell,) = cal.cells(records, levels=[2], calibrations=grid, rl_agents=["random", "q"],
                        ranking={(worse, 2): 0.3, (better, 2): 0.2})
    assert cell.best_rl == better
    assert cal.cells(records, levels=[2], calibrations=grid, rl_agents=["random", "q"],
                     ranking={}) == []  # nothing ranked on tuning seeds: no winner
    ratios = [b["tail_pain"] / a["tail_pain"] for a, b in zip(
        [r for r in records if r["agent"] == "ml@paper"],
        [r for r in records if r["agent"] == cell.best_rl])]
    assert cell.tail_ratio["ml@paper"] == pytest.approx(math.sqrt(ratios[0] * ratios[1]))
    (row,) = cal.rows([cell])
    assert row[0] == "2" and row[-1] == "10-250"
    (sentence,) = cal.conclusions([cell])
    assert sentence.startswith(cal.DEFAULT.label)


def test_an_agent_the_contest_did_not_tune_is_ranked_by_its_defaults_on_tuning_seeds():
    tasks = cal.ranking_plan([("q", 2)], seeds=2, steps=300)
    assert [t.seed for t in tasks] == [1001, 1002]
    assert all(t.agent == "q" and t.mode == "graded" for t in tasks)
    records = [{**run_spec(t).record, "seed_index": t.seed_index} for t in tasks]
    ranking = cal.ranking_of({("dyna", 2): 0.5}, records, [("q", 2), ("falcon", 2)])
    assert ranking[("dyna", 2)] == 0.5 and ("falcon", 2) not in ranking
    assert ranking[("q", 2)] == pytest.approx(sum(r["tail_pain"] for r in records) / 2)
