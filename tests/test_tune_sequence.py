"""A study's sequence of trials is a function of its seed whatever interrupts it; the budget
counts completed trials; the best-so-far after k completed trials."""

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
    assert tally(resumed).completed == tally(uninterrupted).completed == 7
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


def test_the_budget_counts_completed_trials_only(tmp_path: Path) -> None:
    setup = TuneSetup("q", resolve_scenario("paper-3"), "graded", 300, tuple(tuning_seeds(1)))
    study = run_study(setup, tmp_path / "b", trials=6)
    counts = tally(study)
    assert counts.completed == 6 and counts.running == 0
    assert len(study.trials) == 6 + counts.pruned
    best = best_of(study)
    assert best is not None and (best.completed, best.pruned) == (6, counts.pruned)


def test_the_best_so_far_after_k_completed_trials(tmp_path: Path) -> None:
    setup = TuneSetup("q", resolve_scenario("paper-3"), "graded", 300, tuple(tuning_seeds(1)))
    study = run_study(setup, tmp_path / "k", trials=6)
    done = [t for t in sequence(study) if t.state.name == "COMPLETE"]
    curve = best_after(study, [1, 2, 4, 6, 8])
    assert sorted(curve) == [1, 2, 4, 6]  # 8 completed trials do not exist
    for k, point in curve.items():
        first = done[:k]
        want = min(first, key=lambda t: (t.value, first.index(t)))
        assert (point.number, point.value) == (want.number, want.value)
        assert point.overrides == want.user_attrs["overrides"] and point.completed == k
        ran = sequence(study)[: sequence(study).index(done[k - 1]) + 1]
        assert point.finished == len(ran) and point.pruned == len(ran) - k
    assert curve[1].number == done[0].number and done[0].user_attrs.get("defaults")
    assert curve[6] == best_of(study)
    with pytest.raises(TuneError):
        best_after(study, [0])


def test_each_place_has_its_own_seed_and_a_grid_its_own_order() -> None:
    seeds = {position_seed(0, k) for k in range(100)}
    assert len(seeds) == 100 and position_seed(0, 3) != position_seed(1, 3)
    grid = {"scarce": [0.3, 0.4, 0.5, 0.6]}
    a, b = grid_points(grid, seed=0), grid_points(grid, seed=1)
    assert sorted(p["scarce"] for p in a) == grid["scarce"] and a == grid_points(grid, seed=0)
    assert a != b
