"""The calibration grid: worlds recalibrated as stated, the plan complete, cells from runs."""

from __future__ import annotations

import dataclasses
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


def test_a_cell_gives_its_ratio_range_over_the_best_few_parameter_sets():
    grid = (cal.DEFAULT,)
    best, second, third = {"bins": 5}, {"bins": 2}, {"bins": 3, "alpha": 0.2}
    studied = {("q", 2): (best, second, third, second), ("dyna", 2): ({}, {"bins": 2})}
    ranking = {("q", 2): 0.1, ("dyna", 2): 0.4, ("random", 2): 0.5}
    sets = cal.winners(studied, ranking)
    assert list(sets) == [("q", 2)]  # only the size's best-ranked agent's sets run
    extra = cal.plan_sets(sets, seeds=[1, 2], steps=600, calibrations=grid)
    assert len(extra) == 2 * 2  # two sets beyond the first (the repeat runs once), two seeds
    assert {t.params().bins for t in extra} == {2, 3}
    tasks = cal.plan(levels=[2], calibrations=grid, rl_agents=["random", "q"], seeds=[1, 2],
                     params={"q": best}, steps=600)
    records = [{**run_spec(t).record, "seed_index": t.seed_index} for t in tasks + extra]
    (cell,) = cal.cells(records, levels=[2], calibrations=grid, rl_agents=["random", "q"],
                        ranking=ranking, sets=sets)
    assert cell.best_rl == "q" and cell.sets == 3

    def mean_ratio(over):
        q = sorted((r for r in records if r["agent"] == "q"
                    and r.get("overrides") == over), key=lambda r: r["seed_index"])
        ml = sorted((r for r in records if r["agent"] == "ml@paper"),
                    key=lambda r: r["seed_index"])
        assert len(q) == 2
        return math.sqrt(math.prod(a["tail_pain"] / b["tail_pain"] for a, b in zip(q, ml)))

    each = [mean_ratio(o) for o in (best, second, third)]
    assert len(set(each)) == 3  # three learners' runs, not one
    lo, hi = cell.ratio_range["ml@paper"]
    assert (lo, hi) == (pytest.approx(min(each)), pytest.approx(max(each)))
    # the cell reports the best set's runs alone: its tail and ratio are the first set's
    assert cell.tail_ratio["ml@paper"] == pytest.approx(each[0])
    (row,) = cal.rows([cell])
    assert row[5].endswith(f"; best 3 sets {lo:.3g}-{hi:.3g}")
    # Without the sets, the same records of the plan alone give the cell as before.
    (plain,) = cal.cells(records[: len(tasks)], levels=[2], calibrations=grid,
                         rl_agents=["random", "q"], ranking=ranking)
    assert plain.ratio_range == {} and plain.sets == 1 and plain.holds() is None
    assert plain.tail_ratio == cell.tail_ratio
    (sentence,) = cal.conclusions([plain])
    assert "parameter sets" not in sentence and "parameter sets" not in cal.summary([plain])


@pytest.mark.parametrize(("lo", "hi", "holds"),
                         [(20.0, 40.0, "all"), (5.0, 40.0, "some"), (2.0, 5.0, "none")])
def test_a_cells_statement_says_whether_it_holds_for_every_parameter_set(lo, hi, holds):
    cell = cal.Cell(6, cal.DEFAULT, "dyna", {"dyna": 1.0, "ml@paper": 0.05},
                    {"ml@paper": 20.0}, {"ml@paper": "20 [19-21]"}, None, (0, 3),
                    {"ml@paper": (lo, hi)}, 3)
    assert cell.paper == (10, 250) and cell.holds() == holds
    (sentence,) = cal.conclusions([cell])
    at = {k: ("6" if k == holds else "no size") for k in ("all", "some", "none")}
    assert sentence.endswith(
        f" Over the best 3 parameter sets of each size's study it reaches the low end of the "
        f"paper's range with all of them at {at['all']}, with some but not all at "
        f"{at['some']}, with none at {at['none']}.")
    assert f"from {lo:.3g} to {hi:.3g}" in cal.summary([cell])
    assert f"{int(holds == 'all')} cells reach the paper's range with every one" in cal.summary(
        [cell])
    one = dataclasses.replace(cell, ratio_range={}, sets=1)
    assert one.holds() is None and "parameter sets" not in cal.conclusions([one])[0]


@pytest.mark.slow
def test_a_tiny_contest_gives_every_cell_its_range_over_the_studys_best_sets(tmp_path):
    """The grid as the reproduction runs it, at 3 levels: studies, their best three sets, the
    winner's other sets on every calibration, cells with ranges."""
    pytest.importorskip("optuna", reason="the contest's studies are Optuna studies")
    from cogarch.experiments.backends import SerialBackend
    from cogarch.experiments.sweep import run_sweep
    from cogarch.paper import tuned

    budget = tuned.TuneBudget(levels=(3,), trials=4, seeds=1, deep_trials=0)
    contest = tuned.run_contest(budget, ("ml@paper", "ml@extended", "q"), levels=[3], seeds=1,
                                base_seed=7, steps=300, work_dir=tmp_path,
                                backend=SerialBackend())
    studied = {key: s.value for key, s in contest.studies.items()}
    sets = cal.winners(contest.parameter_sets(), studied)
    assert list(sets) == [("q", 3)] and len(sets[("q", 3)]) == 3
    assert sets[("q", 3)][0] == contest.studies[("q", 3)].overrides
    params = {3: {a: dict(s.overrides) for (a, _), s in contest.studies.items()}}
    tasks = cal.plan_with(params, levels=[3], seeds=[1], rl_agents=("q",), steps=300)
    tasks += cal.plan_sets(sets, seeds=[1], steps=300)
    out = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path / "grid")
    records = out.records
    got = cal.cells(records, levels=[3], calibrations=cal.GRID, rl_agents=("q",),
                    ranking=studied, sets=sets)
    assert len(got) == 8
    for cell in got:
        assert cell.best_rl == "q" and cell.sets == 3
        lo, hi = cell.ratio_range["ml@paper"]
        assert lo <= cell.tail_ratio["ml@paper"] <= hi
        assert cell.holds() in ("all", "some", "none")
    assert all("Over the best 3 parameter sets" in s for s in cal.conclusions(got))
