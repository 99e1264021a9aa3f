"""One default set per learner: candidates from each size's study, ranked across sizes on the
tuning seeds by the geometric mean of their tail pains."""

from __future__ import annotations

import math

import pytest

optuna = pytest.importorskip("optuna", reason="the candidates come from Optuna studies")

from cogarch.paper import defaults as d  # noqa: E402
from cogarch.run.loop import run_spec  # noqa: E402


def _scripted(values: list[float | None], alphas: list[float],
              pruned_at: int | None = None) -> optuna.Study:
    """Trials in this order: a float completed with that value, None pruned (at step
    ``pruned_at`` when given: its last report)."""
    from optuna.distributions import FloatDistribution
    from optuna.trial import TrialState, create_trial

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize")
    for i, (v, a) in enumerate(zip(values, alphas, strict=True)):
        study.add_trial(create_trial(
            params={"x": float(i)}, distributions={"x": FloatDistribution(0, 100)},
            value=v, state=TrialState.COMPLETE if v is not None else TrialState.PRUNED,
            intermediate_values={pruned_at: 0.9} if v is None and pruned_at else None,
            user_attrs={"overrides": {"alpha": a}}))
    return study


def _record(levels: int, alpha: float, tail: float, seed_index: int = 0) -> dict:
    return {"agent": "q", "scenario": f"paper-{levels}", "mode": "graded", "steps": 100,
            "seed_index": seed_index, "overrides": {"alpha": alpha}, "tail_pain": tail}


def test_each_study_proposes_its_best_few_and_a_shared_set_counts_once():
    six = _scripted([0.5, None, 0.2, 0.3, 0.1], [0.1, 0.2, 0.3, 0.4, 0.5])
    ten = _scripted([0.6, 0.7, 0.65], [0.3, 0.6, 0.7])  # alpha 0.3 is also 6's second best
    got = d.candidates({10: ten, 6: six}, k=2)
    assert [(c.levels, c.trial, c.value) for c in got] == [
        (6, 4, 0.1), (6, 2, 0.2), (10, 2, 0.65)]
    assert got[0].overrides == {"alpha": 0.5} and got[0].name == "paper-6 trial 4"


def test_with_a_budget_a_study_proposes_only_from_the_trials_that_budget_runs():
    # trials of 1 run each: a completed one uses 1, the pruned one (stopped at step 40 of
    # 100) 0.4; a budget of 3 runs trials 0-3 (0.5, pruned, 0.2, 0.3: 3.4 runs), not trial 4
    six = _scripted([0.5, None, 0.2, 0.3, 0.1], [0.1, 0.2, 0.3, 0.4, 0.5], pruned_at=40)
    six.set_user_attr("steps", 100)
    six.set_user_attr("seeds", [1001])
    assert [c.trial for c in d.candidates({6: six}, k=2, budget=3)] == [2, 3]
    assert [c.trial for c in d.candidates({6: six}, k=2, budget=2)] == [2, 0]
    assert [c.trial for c in d.candidates({6: six}, k=2)] == [4, 2]


def test_the_default_is_best_by_geometric_mean_over_sizes_not_by_one_size():
    a = d.Candidate(6, 0, 0.05, {"alpha": 0.1})  # best at 6, poor at 18
    b = d.Candidate(18, 3, 0.80, {"alpha": 0.2})  # best at 18, fair at 6
    records = [_record(6, 0.1, 0.04), _record(18, 0.1, 0.90),
               _record(6, 0.2, 0.10), _record(18, 0.2, 0.80)]
    ranked = d.standings("q", [b, a], records, levels=(6, 18))
    # geometric: a sqrt(0.04 * 0.90) = 0.190, b sqrt(0.10 * 0.80) = 0.283; plain mean: a 0.47,
    # b 0.45 (b would win it)
    assert [s.candidate for s in ranked] == [a, b]
    assert ranked[0].score == pytest.approx(math.sqrt(0.04 * 0.90))
    assert ranked[0].tails == {6: 0.04, 18: 0.90}
    # a size without records puts the candidate last, with no score
    short = d.standings("q", [a, b], [records[0], *records[2:]], levels=(6, 18))
    assert short[0].candidate == b and math.isnan(short[1].score)


def test_a_candidates_runs_at_its_own_size_repeat_its_trials_runs(tmp_path):
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.tuning.study import TuneSetup, run_study

    seeds = (1001, 1002)
    setup = TuneSetup("q", chain_scenario(2), mode="graded", steps=120, seeds=seeds, seed=3)
    study = run_study(setup, tmp_path / "study", trials=3)
    cands = d.candidates({2: study}, k=3)
    assert cands and all(c.levels == 2 for c in cands)
    plan = d.default_plan("q", cands, levels=(2, 3), seeds=seeds, steps=120)
    assert {t.seed for t in plan} == set(seeds) and {t.steps for t in plan} == {120}
    records = [{**run_spec(t).record, "seed_index": t.seed_index} for t in plan]
    ranked = d.standings("q", cands, records, levels=(2, 3))
    for s in ranked:  # same specs as the trial's runs: the same tail pains, to the bit
        assert s.tails[2] == s.candidate.value and math.isfinite(s.tails[3])
