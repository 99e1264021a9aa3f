"""tools/experiments/study_costs.py: a study's trials counted by state and their run times
added up, the pruned ones' share of both."""

from __future__ import annotations

from datetime import datetime, timedelta

import pytest

optuna = pytest.importorskip("optuna", reason="the costs are read from Optuna studies")

from tools.experiments.study_costs import costs  # noqa: E402


class _Study:
    """The one method :func:`costs` reads, over trials of ``(state, seconds)`` (seconds None:
    still running)."""

    def __init__(self, trials: list[tuple[str, float | None]]) -> None:
        from optuna.trial import FrozenTrial, TrialState

        t0 = datetime(2026, 12, 24, 12, 0, 0)
        self._trials = [
            FrozenTrial(number=i, state=TrialState[state],
                        value=0.5 if state == "COMPLETE" else None, datetime_start=t0,
                        datetime_complete=None if secs is None else t0 + timedelta(seconds=secs),
                        params={}, distributions={}, user_attrs={}, system_attrs={},
                        intermediate_values={}, trial_id=i)
            for i, (state, secs) in enumerate(trials)]

    def get_trials(self, deepcopy: bool = True) -> list:
        return self._trials


def test_pruned_trials_and_their_share_of_the_run_time():
    study = _Study([("COMPLETE", 60.0), ("PRUNED", 30.0), ("PRUNED", 30.0),
                    ("COMPLETE", 120.0), ("RUNNING", None), ("FAIL", 5.0)])
    got = costs(study)  # type: ignore[arg-type]
    assert (got.completed, got.pruned) == (2, 2)  # running and failed trials left out
    assert (got.completed_seconds, got.pruned_seconds) == (180.0, 60.0)
    assert got.row("q-paper-6") == ["q-paper-6", "2", "2", "50 %", "4.0", "25 %"]


def test_a_study_without_trials_has_no_shares():
    assert costs(_Study([])).row("empty") == ["empty", "0", "0", "-", "0.0", "-"]  # type: ignore[arg-type]
