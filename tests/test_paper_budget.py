"""Budget curves count a completed trial as one and a pruned one as the share of its runs it
ran, and read the best-so-far; saturation is the last doubling's gain; experience curves run the
same parameters for multiples of a chain's steps."""

from __future__ import annotations

import math

import pytest

optuna = pytest.importorskip("optuna", reason="budget curves read Optuna studies")

from cogarch.paper import budget as bc  # noqa: E402
from cogarch.run.loop import run_spec  # noqa: E402


def _scripted(values: list[float | None]) -> optuna.Study:
    """Trials in this order: a float completed with that value, None pruned halfway through
    its one run of 100 steps (so it uses half a trial's worth of the budget)."""
    from optuna.distributions import FloatDistribution
    from optuna.trial import TrialState, create_trial

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize")
    study.set_user_attr("steps", 100)
    study.set_user_attr("seeds", [1001])
    for i, v in enumerate(values):
        study.add_trial(create_trial(
            params={"x": float(i)}, distributions={"x": FloatDistribution(0, 100)},
            value=v, state=TrialState.COMPLETE if v is not None else TrialState.PRUNED,
            intermediate_values={10: 0.1, 50: 0.3} if v is None else {10: 0.1, 100: v},
            user_attrs={"overrides": {"alpha": (i + 1) / 100}}))
    return study


def test_a_pruned_trial_costs_its_share_and_the_best_so_far_never_looks_ahead():
    # costs 1, .5, .5, 1, 1, .5, 1, 1: a study of budget k starts a trial while it has used
    # less than k. Counting a pruned trial as nothing would put trial 3 at budget 2; as a
    # whole trial, trial 0 at budget 3 and trial 3 at budget 5.
    study = _scripted([0.5, None, None, 0.4, 0.45, None, 0.2, 0.3])
    points = bc.curve(study, (1, 2, 3, 4, 5, 8))
    assert [(p.budget, p.trial, p.value) for p in points] == [
        (1, 0, 0.5), (2, 0, 0.5), (3, 3, 0.4), (4, 3, 0.4), (5, 6, 0.2)]  # 6.5 used: no 8
    assert [(p.completed, p.pruned) for p in points] == [(1, 0), (1, 2), (2, 2), (3, 2),
                                                          (4, 3)]
    assert points[2].overrides == {"alpha": 0.04}


def test_a_curve_has_flattened_when_its_last_doubling_gains_under_five_percent():
    flat = bc.curve(_scripted([0.5, 0.4, 0.41, 0.39]), (2, 4))
    sat = bc.saturation(flat)
    assert (sat.before, sat.after) == (2, 4) and sat.gain == pytest.approx(0.025) and sat.flat
    rising = bc.saturation(bc.curve(_scripted([0.5, 0.4, 0.41, 0.30]), (2, 4)))
    assert rising.gain == pytest.approx(0.25) and not rising.flat
    assert bc.saturation(bc.curve(_scripted([0.5]), (1, 2))) is None


def test_the_curve_and_experience_runs_report_on_the_evaluation_seeds():
    curves = {("q", 2): bc.curve(_scripted([0.5, 0.4, 0.41, 0.30]), (1, 2, 4))}
    tasks = bc.curve_plan(curves, seeds=[11, 12], steps=80)
    assert len(tasks) == 3 * 2 and {t.seed for t in tasks} == {11, 12}
    records = [{**run_spec(t).record, "seed_index": t.seed_index} for t in tasks]
    rows = bc.budget_rows(curves, records)
    assert [r[2] for r in rows] == ["1", "2", "4"] and all(r[-1] != "-" for r in rows)
    (said,) = bc.budget_sentences(curves, records)
    assert "is still improving (budget 2 -> 4: 25.0 % on the tuning seeds)" in said
    assert "provisional, since q still improves" in said
    (one,) = bc.budget_sentences({("q", 2): curves[("q", 2)][:1]}, records)
    assert "q has one budget only (budget 1)" in one and "has no doubling to judge" in one
    # Experience: the same parameters for 1x and 3x the steps.
    plan = bc.experience_plan({("q", 2): {"alpha": 0.3}}, seeds=[11], multiples={2: (1, 3)},
                              steps=80)
    assert [t.steps for t in plan] == [80, 240]
    records = [{**run_spec(t).record, "seed_index": t.seed_index} for t in plan]
    tails = bc.experience_tails(records, "q", 2, {"alpha": 0.3}, base=80, multiples=(1, 3))
    assert set(tails) == {1, 3} and all(math.isfinite(v) for v in tails.values())
    assert bc.steps_to_reach(tails, max(tails.values()), base=80) in (80, 240)
    assert bc.steps_to_reach(tails, -1.0, base=80) is None
    assert bc.multiples_at(6) == (1, 4, 16, 64) and bc.multiples_at(14) == (1, 4, 16)


def test_a_study_keeps_its_best_few_parameter_sets_best_first():
    from pathlib import Path

    from cogarch.paper import tuned

    study = _scripted([0.5, None, 0.3, 0.4, 0.3, 0.6])  # a tie goes to the earlier trial
    sets = tuned.best_sets(study, 2, {"alpha": 0.03})
    assert sets == ({"alpha": 0.03}, {"alpha": 0.05}, {"alpha": 0.04})
    assert tuned.best_sets(study, 2, {"alpha": 0.03}, k=1) == ({"alpha": 0.03},)
    assert len(tuned.best_sets(_scripted([0.5, None]), 0, {"alpha": 0.01})) == 1
    kept = tuned.Study("q", 6, Path("."), 5, {"alpha": 0.03}, 0.3, 6, 1, 1.0, None, sets)
    bare = tuned.Study("dyna", 6, Path("."), 5, {"bins": 2}, 0.2, 6, 1, 1.0)
    contest = tuned.Contest(tuned.TuneBudget(), {6: 100},
                            {("q", 6): kept, ("dyna", 6): bare})
    assert contest.parameter_sets() == {("q", 6): sets, ("dyna", 6): ({"bins": 2},)}


def test_the_tabular_learners_longer_budget_applies_only_to_them_at_6_and_10_levels():
    from cogarch.paper.tuned import TuneBudget, tabular_budget

    long = TuneBudget(levels=(6, 10, 14), trials=64, tabular_trials=128)
    assert [long.trials_at("q", n) for n in (6, 10, 14)] == [128, 128, 64]
    assert long.trials_at("dyna@untuned", 10) == 128
    assert [long.trials_at(a, 6) for a in ("ml", "ml@extended", "falcon", "oracle")] == [64] * 4
    assert long.trials_at("dqn", 6) == long.deep_trials
    common = TuneBudget(levels=(6, 10), trials=64)
    assert common.trials_at("q", 6) == 64 and tabular_budget(common) == ""
    assert tabular_budget(long) == (
        "; Q and Dyna-Q with 128 trials at 6 and 10 levels, whose trials cost seconds")


def test_the_contest_tools_read_only_studies_of_graded_chains(tmp_path):
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.tuning.study import TuneError, TuneSetup, run_study

    with pytest.raises(TuneError, match="no study here"):
        bc.read_chain_study(tmp_path / "none")
    graded = TuneSetup("q", resolve_scenario("paper-2"), "graded", 100, (1001, 1002))
    run_study(graded, tmp_path / "g", trials=1)
    chain = bc.read_chain_study(tmp_path / "g")
    assert (chain.agent, chain.levels, chain.steps, chain.seeds) == ("q", 2, 100, (1001, 1002))
    normal = TuneSetup("q", resolve_scenario("paper-2"), "normal", 100, (1001,))
    run_study(normal, tmp_path / "n", trials=1)
    with pytest.raises(TuneError, match="expected a graded paper-N chain"):
        bc.read_chain_study(tmp_path / "n")
