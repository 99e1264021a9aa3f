"""The study's pruner, by its public behaviour on scripted trials: it keeps a trial better than
the completed ones and stops a worse one (lower mean pain is better)."""

from __future__ import annotations

import pytest

optuna = pytest.importorskip("optuna", reason="the pruner is an Optuna pruner")

from cogarch.tuning.study import pruner  # noqa: E402


def _study_with_completed(values_at_step_2: list[float]) -> optuna.Study:
    """A study whose completed trials reported these values at step 2 (and 0.5 at step 1)."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize", pruner=pruner(startup=2, warmup=2))
    for v in values_at_step_2:
        trial = study.ask()
        trial.report(0.5, 1)
        trial.report(v, 2)
        study.tell(trial, v)
    return study


def _should_prune(study: optuna.Study, steps: dict[int, float]) -> bool:
    trial = study.ask()
    for step, value in steps.items():
        trial.report(value, step)
    out = trial.should_prune()
    study.tell(trial, state=optuna.trial.TrialState.PRUNED if out else optuna.trial.TrialState.FAIL)
    return out


def test_of_two_scripted_trials_the_better_is_kept_and_the_worse_stopped() -> None:
    study = _study_with_completed([0.30, 0.50])  # median at step 2: 0.40
    assert not _should_prune(study, {1: 0.5, 2: 0.20})  # better than the median: kept
    assert _should_prune(study, {1: 0.5, 2: 0.60})  # worse: stopped


def test_it_compares_the_latest_value_not_the_best_one() -> None:
    study = _study_with_completed([0.30, 0.50])
    # Low early, high at the latest step: the latest value decides.
    assert _should_prune(study, {1: 0.01, 2: 0.60})
    assert not _should_prune(study, {1: 0.99, 2: 0.20})


def test_no_pruning_before_the_warmup_step_or_the_startup_trials() -> None:
    study = _study_with_completed([0.30, 0.50])
    assert not _should_prune(study, {1: 0.99})  # step 1 < warmup 2
    young = _study_with_completed([0.30])  # 1 completed < startup 2
    assert not _should_prune(young, {1: 0.5, 2: 0.99})
