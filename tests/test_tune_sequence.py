"""A study's sequence of trials is a function of its seed whatever interrupts it; the budget
counts a completed trial as one and a pruned trial as the share of its runs it ran; the
best-so-far at a budget of k."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

optuna = pytest.importorskip("optuna", reason="cogarch tune needs Optuna (the tune extra)")

from cogarch.scenario.builtin import resolve_scenario  # noqa: E402
from cogarch.tuning.sampling import grid_points, position_seed  # noqa: E402
from cogarch.tuning.study import (  # noqa: E402
    STUDY_NAME,
    TuneError,
    TuneSetup,
    best_after,
    best_of,
    run_study,
    sequence,
    tally,
    tuning_seeds,
    within,
)

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _load(out: Path) -> optuna.Study:
    return optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{out / 'study.db'}")


def _path(study: optuna.Study) -> list[tuple[str, dict, float | None, int]]:
    return [(t.state.name, t.params, t.value, t.user_attrs["position"]) for t in sequence(study)]


def _running(trials: list) -> bool:
    return any(t.state.name == "RUNNING" and t.params for t in trials)


def _frozen_in_a_trial(proc: subprocess.Popen, out: Path) -> bool:
    """Stop ``proc`` (SIGSTOP) and say whether it is still inside a trial; if the trial ended
    in between (a trial takes tens of milliseconds, the poll as long: CI saw the kill land
    between two trials), let it go on. Stopped, the kill that follows lands in that trial."""
    proc.send_signal(signal.SIGSTOP)
    try:
        inside = _running(_load(out).trials)
    except Exception:  # the study's file locked by the stopped writer: look again later
        inside = False
    if not inside:
        proc.send_signal(signal.SIGCONT)
    return inside


@pytest.mark.slow
def test_a_killed_and_resumed_study_runs_the_trials_of_an_uninterrupted_one(
    tmp_path: Path,
) -> None:
    """kill -9 of a real ``cogarch tune`` in a trial, after two completed; the same command
    resumes it; the sequence (parameters, values, pruned or not) is the uninterrupted one's."""
    argv = [sys.executable, "-m", "cogarch", "tune", "q", "paper-6", "--mode", "graded",
            "--trials", "7", "--steps", "1500", "--seeds", "1", "-q"]
    whole = subprocess.run([*argv, "--out", str(tmp_path / "whole")], env=ENV,
                           capture_output=True, text=True, timeout=900)
    assert whole.returncode == 0, whole.stderr
    out = tmp_path / "cut"
    proc = subprocess.Popen([*argv, "--out", str(out)], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    try:
        while True:
            assert proc.poll() is None, "finished before it could be killed"
            assert time.monotonic() < deadline, "no two trials completed in 300 s"
            try:
                trials = _load(out).trials if (out / "study.db").exists() else []
            except Exception:  # created but not initialised yet
                trials = []
            done = sum(t.state.name == "COMPLETE" for t in trials)
            if done >= 2 and _running(trials) and _frozen_in_a_trial(proc, out):
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    cut = _load(out)
    assert any(t.state.name == "RUNNING" for t in cut.trials)
    again = subprocess.run([*argv, "--out", str(out)], env=ENV, capture_output=True, text=True,
                           timeout=900)
    assert again.returncode == 0, again.stderr
    resumed, uninterrupted = _load(out), _load(tmp_path / "whole")
    assert [t.state.name for t in resumed.trials].count("FAIL") >= 1  # the killed trial
    assert _path(resumed) == _path(uninterrupted)
    assert tally(resumed) == tally(uninterrupted) and tally(resumed).runs >= 7
    assert best_of(resumed) is not None
    cut_best = yaml.safe_load((out / "best.yaml").read_text())
    whole_best = yaml.safe_load((tmp_path / "whole" / "best.yaml").read_text())
    for doc in (cut_best, whole_best):  # the failed trial took a trial number: only that moves
        doc["tuned"].pop("trial")
    assert cut_best == whole_best


def test_a_stopped_trial_is_drawn_again_from_its_place(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A trial that fails mid-way (here: an error after its first draw) frees its place: the
    resumed study's next trial takes it and draws the same parameters; the failed one is not
    counted, and the sequence is the uninterrupted one's."""
    from cogarch.tuning.study import Objective

    setup = TuneSetup("q", resolve_scenario("paper-2"), "graded", 100, (1001,))
    whole = run_study(setup, tmp_path / "whole", trials=4)

    class Stop(Exception):
        pass

    original = Objective.__call__
    calls: list[int] = []

    def dies_third(self: Objective, trial: optuna.Trial) -> float:
        calls.append(trial.number)
        if len(calls) == 3:
            trial.suggest_int("bins", 2, 6)  # a draw, then the process "dies"
            raise Stop()
        return original(self, trial)

    monkeypatch.setattr(Objective, "__call__", dies_third)
    with pytest.raises(Stop):
        run_study(setup, tmp_path / "cut", trials=4)
    monkeypatch.setattr(Objective, "__call__", original)
    resumed = run_study(setup, tmp_path / "cut", trials=4)
    assert [t.state.name for t in resumed.trials].count("FAIL") == 1
    assert _path(resumed) == _path(whole)


def _steps_used(trial: optuna.trial.FrozenTrial, whole: int) -> int:
    """What the budget charges a finished trial, worked out here from its reports."""
    if trial.state.name == "COMPLETE":
        return whole
    return max(trial.intermediate_values)  # pruned at its last report


def test_the_budget_counts_a_pruned_trial_by_the_share_of_its_runs(tmp_path: Path) -> None:
    setup = TuneSetup("q", resolve_scenario("paper-3"), "graded", 300, tuple(tuning_seeds(2)))
    study = run_study(setup, tmp_path / "b", trials=6)
    whole = 2 * 300
    trials = sequence(study)
    counts = tally(study)
    assert counts.pruned > 0 and counts.running == 0  # else this test would say nothing
    shares = [_steps_used(t, whole) for t in trials]
    assert all(0 < s < whole for t, s in zip(trials, shares) if t.state.name == "PRUNED")
    assert counts.used == sum(shares) and counts.whole == whole
    # it started no trial once 6 trials' worth was used, and it used 6 before it stopped
    assert sum(shares[:-1]) < 6 * whole <= sum(shares)
    assert counts.completed < 6  # a pruned trial is not free: fewer than 6 completed
    best = best_of(study)
    assert best is not None and (best.completed, best.pruned) == (counts.completed, counts.pruned)
    assert best.runs == counts.runs


def test_the_best_so_far_at_a_budget_reads_only_what_that_budget_runs(tmp_path: Path) -> None:
    setup = TuneSetup("q", resolve_scenario("paper-3"), "graded", 300, tuple(tuning_seeds(2)))
    study = run_study(setup, tmp_path / "k", trials=6)
    whole = 2 * 300
    trials = sequence(study)
    curve = best_after(study, [1, 2, 4, 6, 8])
    assert sorted(curve) == [1, 2, 4, 6]  # a budget of 8 was never used up
    for k, point in curve.items():
        used, ran = 0, []
        for t in trials:  # a study of budget k starts a trial while it has used less than k
            if used >= k * whole:
                break
            ran.append(t)
            used += _steps_used(t, whole)
        done = [t for t in ran if t.state.name == "COMPLETE"]
        want = min(done, key=lambda t: (t.value, done.index(t)))
        assert (point.number, point.value) == (want.number, want.value)
        assert point.overrides == want.user_attrs["overrides"]
        assert (point.finished, point.completed) == (len(ran), len(done))
        assert point == best_of(study, k)
    assert curve[1].number == trials[0].number and trials[0].user_attrs.get("defaults")
    assert curve[6] == best_of(study)
    for bad in (0, -1, 2.5, True):  # every reader of a budget refuses these
        with pytest.raises(TuneError, match="positive number"):
            best_after(study, [bad])
        with pytest.raises(TuneError, match="positive number"):
            within(study, bad)
        with pytest.raises(TuneError, match="positive number"):
            best_of(study, bad)


def test_a_format_3_study_is_continued_under_the_new_budget(tmp_path: Path) -> None:
    """Format 3 drew, ran and pruned the same trials, its budget counting completed ones only:
    it is continued (and marked format 4), and read up to the new budget."""
    setup = TuneSetup("q", resolve_scenario("paper-3"), "graded", 300, tuple(tuning_seeds(2)))
    whole = run_study(setup, tmp_path / "whole", trials=3)
    old = run_study(setup, tmp_path / "old", trials=2)
    old.set_user_attr("format", 3)
    went_on = run_study(setup, tmp_path / "old", trials=3)
    assert went_on.user_attrs["format"] == 4 and went_on.user_attrs["continued_from_format"] == 3
    assert _path(went_on) == _path(whole)


def test_each_place_has_its_own_seed_and_a_grid_its_own_order() -> None:
    seeds = {position_seed(0, k) for k in range(100)}
    assert len(seeds) == 100 and position_seed(0, 3) != position_seed(1, 3)
    grid = {"scarce": [0.3, 0.4, 0.5, 0.6]}
    a, b = grid_points(grid, seed=0), grid_points(grid, seed=1)
    assert sorted(p["scarce"] for p in a) == grid["scarce"] and a == grid_points(grid, seed=0)
    assert a != b
