"""``cogarch tune``: declared search spaces, held-out seeds, reproducible and resumable studies,
pruning, ``--params`` files, and bad input exiting 2."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from cli_helpers import cli
from cogarch.agents import agent_entry, agent_params
from cogarch.agents.search import (
    Choice,
    FloatRange,
    IntRange,
    describe_range,
    dimension_name,
    search_space,
)
from cogarch.experiments.tasks import derive_seeds
from cogarch.scenario.builtin import resolve_scenario

optuna = pytest.importorskip("optuna", reason="cogarch tune needs Optuna (the tune extra)")

from cogarch.tuning.study import (  # noqa: E402  (after the skip: it needs optuna to run)
    MAX_TUNING_SEEDS,
    STUDY_NAME,
    TuneError,
    TuneSetup,
    best_of,
    run_study,
    tally,
    tuning_seeds,
)

ROOT = Path(__file__).resolve().parent.parent
TUNED = ("q", "dyna", "falcon", "ml", "oracle", "dqn", "ppo")


@pytest.mark.parametrize("name", TUNED)
def test_declared_ranges_are_values_the_model_accepts(name: str) -> None:
    params_cls = agent_entry(name).classes()[1]
    dims = search_space(params_cls)
    assert dims, f"{name} declares no search space"
    defaults = params_cls().model_dump()
    for dim in dims:
        assert dim.field in params_cls.model_fields and dim.why
        if isinstance(dim, Choice):
            values = list(dim.values)
        else:
            assert isinstance(dim, IntRange | FloatRange) and dim.low < dim.high
            values = [dim.low, dim.high]
        for v in values:
            if isinstance(dim, FloatRange) and dim.index is not None:
                whole = list(defaults[dim.field])
                whole[dim.index] = v
                v = whole
            agent_params(name, {dim.field: v})  # raises if the range leaves the model's bounds


def test_the_docs_list_every_declared_range() -> None:
    text = (ROOT / "docs" / "tuning.md").read_text(encoding="utf-8")
    for name in TUNED:
        for dim in search_space(agent_entry(name).classes()[1]):
            row = f"| {name} | `{dimension_name(dim)}` | {describe_range(dim)} |"
            assert row in text, row


def test_random_has_nothing_to_tune(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert search_space(agent_entry("random").classes()[1]) == ()
    code, _, err = cli(["tune", "random", "paper-6", "--out", str(tmp_path / "t")], capsys)
    assert code == 2 and "empty search space" in err
    assert not (tmp_path / "t").exists()


def test_tuning_seeds_are_never_evaluation_seeds() -> None:
    tuning = set(tuning_seeds(MAX_TUNING_SEEDS))
    for base in (0, 1):  # compare, sweep and reproduce derive theirs from --base-seed
        assert not tuning & set(derive_seeds(base, 10_000))
    for levels in (6, 10, 14, 18):  # a plain `cogarch run` uses the scenario's own seed
        assert resolve_scenario(f"paper-{levels}").seed not in tuning
    with pytest.raises(TuneError):
        tuning_seeds(0)


def _setup(agent: str = "q", steps: int = 1000, seeds: int = 1, seed: int = 0) -> TuneSetup:
    return TuneSetup(agent, resolve_scenario("paper-6"), "graded", steps,
                     tuple(tuning_seeds(seeds)), seed=seed)


def _trials(study: optuna.Study) -> list[tuple[str, dict, float | None]]:
    return [(t.state.name, t.params, t.value) for t in study.trials]


@pytest.mark.slow
def test_a_study_is_reproducible_from_its_seed(tmp_path: Path) -> None:
    a = run_study(_setup(steps=500), tmp_path / "a", trials=4)
    b = run_study(_setup(steps=500), tmp_path / "b", trials=4)
    c = run_study(_setup(steps=500, seed=1), tmp_path / "c", trials=2)
    assert tally(a).runs >= 4 and tally(a) == tally(b) and _trials(a) == _trials(b)
    assert best_of(a) == best_of(b)
    assert [t.params for t in c.trials] != [t.params for t in a.trials[:2]]


@pytest.mark.slow
def test_the_oracles_grid_is_searched_point_by_point(tmp_path: Path) -> None:
    """The oracle's scarce on the floors' grid: each of the 7 points once, then the study ends."""
    setup = TuneSetup("oracle", resolve_scenario("paper-6"), "normal", 300, (1001,))
    study = run_study(setup, tmp_path / "o", trials=9)
    scarce = sorted(t.params["scarce"] for t in study.trials)
    assert scarce == [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]


def test_a_finished_grid_study_run_again_adds_no_trial(tmp_path: Path) -> None:
    """Asking a grid study for more trials than points must not re-run a point."""
    setup = TuneSetup("oracle", resolve_scenario("paper-2"), "normal", 60, (1001,))
    first = run_study(setup, tmp_path / "o", trials=12)
    again = run_study(setup, tmp_path / "o", trials=12)
    assert len(first.trials) == len(again.trials) == 7


def test_the_first_trial_of_a_sampled_study_is_the_defaults(tmp_path: Path) -> None:
    setup = _setup(steps=200)
    study = run_study(setup, tmp_path / "d", trials=2)
    first = study.trials[0]
    assert first.user_attrs.get("defaults") is True
    base = setup.base_values()
    for dim in setup.space():
        index = getattr(dim, "index", None)
        want = base[dim.field] if index is None else base[dim.field][index]
        assert first.params[dimension_name(dim)] == want
    assert "defaults" not in study.trials[1].user_attrs
    best = best_of(study)
    assert best is not None and best.value <= first.value


def test_defaults_outside_the_space_are_not_a_trial() -> None:
    from cogarch.tuning.study import default_point

    dims = (FloatRange("alpha", 0.1, 0.9, why="w"), Choice("bins", (2, 3), why="w"),
            FloatRange("scarce", 0.3, 0.9, step=0.1, why="w"))
    assert default_point(dims, {"alpha": 0.5, "bins": 3, "scarce": 0.5}) == {
        "alpha": 0.5, "bins": 3, "scarce": 0.5}
    assert default_point(dims, {"alpha": 0.95, "bins": 3, "scarce": 0.5}) is None
    assert default_point(dims, {"alpha": 0.5, "bins": 5, "scarce": 0.5}) is None
    assert default_point(dims, {"alpha": 0.5, "bins": 3, "scarce": 0.55}) is None


@pytest.mark.slow
def test_bad_trials_are_pruned(tmp_path: Path) -> None:
    """8 trials of q at 2,000 steps x 2 seeds: 1 was pruned when measured (seed 0)."""
    study = run_study(_setup(steps=2000, seeds=2), tmp_path / "p", trials=8)
    pruned = [t for t in study.trials if t.state.name == "PRUNED"]
    assert pruned, "no trial was pruned"
    for t in pruned:  # stopped before its last run ended
        assert max(t.intermediate_values) < 2 * 2000
    best = best_of(study)
    # a pruned trial uses the share of its runs it ran: fewer than 8 completed, 8 used
    assert best is not None and best.pruned == len(pruned) and best.completed < 8
    assert best.finished == best.completed + len(pruned) == len(study.trials)
    assert best.runs == pytest.approx(best.completed + sum(
        max(t.intermediate_values) / (2 * 2000) for t in pruned)) and best.runs >= 8


@pytest.mark.slow
def test_tune_writes_best_yaml_that_run_applies(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "study"
    code, stdout, err = cli(["tune", "q", "paper-6", "--mode", "graded", "--trials", "2",
                             "--steps", "300", "--seeds", "1", "--out", str(out)], capsys)
    assert code == 0, err
    assert "mean tail pain" in stdout and (out / "study.db").exists()
    doc = yaml.safe_load((out / "best.yaml").read_text())
    best = doc["agents"]["q"]
    assert set(best) == {"bins", "readings", "pain_bins", "alpha", "discount", "explore_fraction",
                         "initial_q"}
    assert doc["tuned"]["agent"] == "q" and doc["tuned"]["seeds"] == [1001]
    record = tmp_path / "r.json"
    code, _, err = cli(["run", "paper-6", "--agent", "q", "--steps", "300", "--quiet",
                        "--params", str(out / "best.yaml"), "--set", "q.bins=6",
                        "--out", str(record)], capsys)
    assert code == 0, err
    import json

    overrides = json.loads(record.read_text())["overrides"]
    assert overrides == {**best, "bins": 6}  # the file's values; --set wins per key
    # the study is continued, not restarted: one more trial, the first two kept
    before = [t.params for t in optuna.load_study(
        study_name=STUDY_NAME, storage=f"sqlite:///{out / 'study.db'}").trials]
    code, _, err = cli(["tune", "q", "paper-6", "--mode", "graded", "--trials", "3",
                        "--steps", "300", "--seeds", "1", "--out", str(out), "-q"], capsys)
    assert code == 0, err
    after = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{out / 'study.db'}")
    assert [t.params for t in after.trials][:2] == before and len(after.trials) == 3


def test_a_database_of_another_study_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "study"
    args = ["--trials", "1", "--steps", "200", "--seeds", "1", "--out", str(out), "-q"]
    assert cli(["tune", "q", "paper-6", *args], capsys)[0] == 0
    for other, why in [
        (["tune", "dyna", "paper-6", *args], "agent 'q' (asked: 'dyna')"),
        (["tune", "q", "paper-10", *args], "scenario 'paper-6' (asked: 'paper-10')"),
        (["tune", "q", "paper-6", "--mode", "normal", *args], "mode"),
        (["tune", "q", "paper-6", *args, "--steps", "300"], "steps 200 (asked: 300)"),
        (["tune", "q", "paper-6", *args, "--seeds", "2"], "seeds"),
    ]:
        code, _, err = cli(other, capsys)
        assert code == 2 and "a study of another setup" in err and why in err, err
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "study.db").write_text("not a database\n")
    code, _, err = cli(["tune", "q", "paper-6", "--trials", "1", "--steps", "200",
                        "--out", str(junk)], capsys)
    assert code == 2 and "study.db" in err and "Traceback" not in err


def test_tune_help_is_plain(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = cli(["tune", "--help"], capsys)
    assert code == 0 and out.startswith("Usage: cogarch tune [OPTIONS] AGENT SCENARIO\n")
    assert "--trials N" in out and "--timeout SECONDS" in out and "<int>" not in out


def test_unknown_agent_and_bad_flags_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = cli(["tune", "dyan", "paper-6"], capsys)
    assert code == 2 and "unknown agent 'dyan'" in err and "did you mean 'dyna'" in err
    assert cli(["tune", "q", "paper-6", "--trials", "0"], capsys)[0] == 2
    assert cli(["tune", "q", "paper-6", "--seeds", "0"], capsys)[0] == 2
    assert cli(["tune", "q", "paper-6", "--timeout", "-1"], capsys)[0] == 2


@pytest.mark.parametrize(
    ("text", "agent", "expected"),
    [
        ("agents: [\n", "dyna", "p.yaml:2:1: YAML syntax error"),
        ("agents:\n  dyna:\n    bins: 2\n    bogus: 1\n", "dyna", "p.yaml:4:5: agents.dyna.bogus: "
         "unknown key 'bogus'"),
        ("agents:\n  dyna:\n    bins: 0\n", "dyna", "p.yaml:3:11: agents.dyna.bins:"),
        ("agents:\n  dyna:\n    bins: 2\nextra: 1\n", "dyna", "p.yaml:4:1: extra: unknown key"),
        ("agents:\n  q:\n    bins: 2\n", "dyna", "p.yaml:2:3: agents.q: agent 'q' is not in "
         "this run"),
        ("agents:\n  qq:\n    bins: 2\n", "dyna", "p.yaml:2:3: agents.qq: unknown agent 'qq'"),
        ("agents:\n  ml:\n    preset: extended\n", "ml", "p.yaml:3:5: agents.ml.preset: a "
         "preset is the run's choice"),
        ("- 1\n", "dyna", "p.yaml:1:1: the top level must be a mapping"),
        ("tuned: {}\n", "dyna", "missing required key 'agents'"),
    ],
)
def test_a_bad_params_file_exits_2_with_its_place(
    text: str, agent: str, expected: str, capsys: pytest.CaptureFixture[str], tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("p.yaml").write_text(text)
    for argv in (
        ["run", "paper-6", "--agent", agent, "--steps", "100", "-q", "--params", "p.yaml"],
        ["compare", "paper-6", "--agents", f"{agent},random", "--steps", "100", "--seeds", "1",
         "-q", "--params", "p.yaml", "--workers", "1"],
        ["sweep", "--levels", "6", "--agents", agent, "--steps", "100", "--seeds", "1", "-q",
         "--params", "p.yaml", "--workers", "1", "--out", "sw"],
    ):
        code, _, err = cli(argv, capsys)
        assert code == 2 and expected in err, (argv[0], err)
        assert "Traceback" not in err
    assert not Path("sw").exists()


@pytest.mark.slow
def test_trials_in_worker_processes_stop_at_the_total(tmp_path: Path) -> None:
    study = run_study(_setup(steps=300), tmp_path / "w", trials=5, workers=2)
    states = [t.state.name for t in study.trials if not t.user_attrs.get("surplus")]
    assert set(states) <= {"COMPLETE", "PRUNED"} and tally(study).runs >= 5
    # the workers stop at the budget: only trials already running when it filled go past it
    assert tally(study).runs < 5 + 2
    assert best_of(study) is not None


def _count(db: Path) -> tuple[int, int]:
    """(finished, running) trials of the study in ``db``."""
    study = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{db}")
    states = [t.state.name for t in study.trials]
    return states.count("COMPLETE") + states.count("PRUNED"), states.count("RUNNING")


@pytest.mark.slow
def test_a_killed_study_resumes(tmp_path: Path) -> None:
    """kill -9 after two trials finished; the same command finishes the study and keeps them."""
    out = tmp_path / "study"
    db = out / "study.db"
    argv = [sys.executable, "-m", "cogarch", "tune", "q", "paper-6", "--mode", "graded",
            "--trials", "6", "--steps", "3000", "--seeds", "1", "--out", str(out), "-q"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    try:
        while True:
            assert proc.poll() is None, "finished before it could be killed"
            assert time.monotonic() < deadline, "no two trials finished in 120 s"
            if db.exists():
                try:
                    done, _ = _count(db)
                except Exception:  # created but not initialised yet
                    done = 0
                if done >= 2:
                    break
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    study = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{db}")
    kept = {t.number: (t.params, t.value) for t in study.trials
            if t.state.name in ("COMPLETE", "PRUNED")}
    assert 2 <= len(kept) < 6
    stale = [t.number for t in study.trials if t.state.name == "RUNNING"]
    assert not (out / "best.yaml").exists()
    done = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    study = optuna.load_study(study_name=STUDY_NAME, storage=f"sqlite:///{db}")
    states = {t.number: t.state.name for t in study.trials}
    assert tally(study).runs >= 6
    assert "RUNNING" not in states.values()
    for n in stale:  # the trial the kill interrupted failed; its place went to the next one
        assert states[n] == "FAIL"
        old = study.trials[n]
        drawn = old.params  # the kill may land between two draws: a prefix
        place = old.user_attrs.get("position")
        if place is None:  # killed before it took a place: nothing to try again
            continue
        again = [t for t in study.trials if t.user_attrs.get("position") == place
                 and t.state.name in ("COMPLETE", "PRUNED")]
        assert len(again) == 1
        assert {k: again[0].params[k] for k in drawn} == drawn
    for n, (params, value) in kept.items():
        assert (study.trials[n].params, study.trials[n].value) == (params, value)
    assert yaml.safe_load((out / "best.yaml").read_text())["tuned"]["runs"] >= 6



def test_studies_in_processes_end_at_once_when_stopped():
    """Issue 32: a stop (a signal, Ctrl-C, the caller gone) waited for every study in flight
    to finish (reproduce took seconds to exit); the processes are now ended at once."""
    import time

    from cogarch.tuning.study import studies_in_processes

    calls = {i: (time.sleep, (0.0 if i == 0 else 120.0,)) for i in range(4)}
    start = time.monotonic()
    studies = studies_in_processes(calls, workers=2)
    assert next(studies) == (0, None)
    studies.close()  # as when KeyboardInterrupt or a signal's stop request leaves the loop
    assert time.monotonic() - start < 60  # not the 120 s a study in flight would take


def test_a_trial_another_worker_told_is_counted_once() -> None:
    """CI, 2026-12-24: two workers popped one queued trial; the second one's tell was refused
    with ValueError("Cannot tell a COMPLETE trial.") (Optuna's other error for the same race,
    UpdateFinishedTrialError, was already taken), which failed the worker."""
    import optuna

    from cogarch.tuning.study import work

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study()
    calls = []

    def objective(trial: optuna.Trial) -> float:
        calls.append(trial.number)
        if len(calls) == 1:  # the other worker tells this trial first
            study.tell(trial.number, 0.5)
        return 0.25

    work(study, objective, trials=2, points=None, deadline=None, shared=False)  # type: ignore[arg-type]
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(calls) == 2 and [t.value for t in done] == [0.5, 0.25]
