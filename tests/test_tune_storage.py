"""``cogarch tune --storage URL`` on a real PostgreSQL server the tests start themselves, and
``--backend dask`` on a local cluster: several workers finish one study, each trial once; a
killed worker's trial is retried; bad databases exit 2 with one line and no password."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml

optuna = pytest.importorskip("optuna", reason="cogarch tune needs Optuna (the tune extra)")

import postgres_server  # noqa: E402
from cogarch.scenario.builtin import resolve_scenario  # noqa: E402
from cogarch.tuning.study import (  # noqa: E402
    TuneSetup,
    best_of,
    open_study,
    sequence,
    tally,
    tuning_seeds,
)
from cogarch.tuning.storage import StudyPlace, masked, open_storage  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
TUNE = ["tune", "q", "paper-3", "--mode", "graded", "--steps", "200", "--seeds", "1", "-q"]


@pytest.fixture(scope="module")
def server() -> Iterator[postgres_server.Server]:
    try:
        with postgres_server.start() as srv:
            yield srv
    except postgres_server.Unavailable as exc:
        pytest.skip(f"no PostgreSQL server: {exc}")


_count = [0]


@pytest.fixture
def database(server: postgres_server.Server) -> str:
    """A fresh empty database on the server; its URL."""
    _count[0] += 1
    name = f"studies_{os.getpid()}_{_count[0]}"
    server.execute(f"CREATE DATABASE {name}")
    return server.url(name)


def _tune(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "cogarch", *TUNE, *args], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _setup() -> TuneSetup:
    return TuneSetup("q", resolve_scenario("paper-3"), "graded", 200, tuple(tuning_seeds(1)))


def _study(url: str, name: str) -> optuna.Study:
    return optuna.load_study(study_name=name, storage=open_storage(StudyPlace(Path("."), url,
                                                                              name)))


def _one_study_of(study: optuna.Study, trials: int) -> None:
    """The budget of ``trials`` trials' worth of runs used up (a pruned trial counts its
    share), overshot by less than the one trial a second worker may finish meanwhile; each
    place in the sequence once, nothing left running."""
    used = tally(study)
    assert used.running == 0
    assert trials <= used.runs < trials + 1, (used, [t.state.name for t in study.trials])
    places = [t.user_attrs["position"] for t in sequence(study)]
    assert sorted(places) == list(range(len(places)))


@pytest.mark.slow
def test_two_commands_on_one_postgres_study_finish_it_once(tmp_path: Path, database: str) -> None:
    a = _tune("--trials", "8", "--storage", database, "--study", "shared", "--out",
              str(tmp_path / "a"))
    b = _tune("--trials", "8", "--storage", database, "--study", "shared", "--out",
              str(tmp_path / "b"))
    outs = [p.communicate(timeout=600) for p in (a, b)]
    assert a.returncode == 0 and b.returncode == 0, outs
    study = _study(database, "shared")
    _one_study_of(study, 8)
    assert len({t.number for t in sequence(study)}) == len(sequence(study))
    best = best_of(study)
    assert best is not None
    for folder in ("a", "b"):  # whichever finished, best.yaml is the study's best
        doc = yaml.safe_load((tmp_path / folder / "best.yaml").read_text())
        assert doc["tuned"]["trial"] == best.number and doc["tuned"]["runs"] >= 8
        assert doc["tuned"]["trials"] == best.completed and doc["tuned"]["runs"] == \
            round(best.runs, 4)
        assert doc["agents"]["q"] == best.overrides
    # the storage alone writes best.yaml again, running nothing
    again = subprocess.run([sys.executable, "-m", "cogarch", *TUNE, "--trials", "8",
                            "--storage", database, "--study", "shared", "--best-only",
                            "--out", str(tmp_path / "c")],
                           env=ENV, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert yaml.safe_load((tmp_path / "c" / "best.yaml").read_text())["tuned"]["trial"] == \
        best.number
    assert len(_study(database, "shared").trials) == len(study.trials)
    for out, err in outs:
        assert postgres_server.PASSWORD not in out + err


@pytest.mark.slow
def test_a_postgres_study_on_a_local_dask_cluster(tmp_path: Path, database: str) -> None:
    proc = _tune("--trials", "6", "--storage", database, "--backend", "dask", "--workers", "2",
                 "--out", str(tmp_path / "d"))
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    _one_study_of(_study(database, "d"), 6)


@pytest.mark.slow
def test_a_killed_workers_trial_is_retried_by_another(tmp_path: Path, database: str) -> None:
    """kill -9 of a worker in a trial; a second worker fails it once its heartbeat is stale
    (30 s), runs its place again and finishes the study."""
    slow = ["--steps", "3000"]
    args = ["--trials", "4", "--storage", database, "--study", "k", *slow]
    first = subprocess.Popen([sys.executable, "-m", "cogarch", *TUNE, *args, "--out",
                              str(tmp_path / "k1")], env=ENV, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE)
    deadline = time.monotonic() + 180
    try:
        while True:
            assert first.poll() is None, "finished before it could be killed"
            assert time.monotonic() < deadline, "no trial ran in 180 s"
            try:
                trials = _study(database, "k").trials
            except Exception:  # not created yet
                trials = []
            done = sum(t.state.name == "COMPLETE" for t in trials)
            if done >= 1 and any(t.state.name == "RUNNING" for t in trials):
                break
            time.sleep(0.1)
        first.send_signal(signal.SIGKILL)
    finally:
        first.wait()
    killed = [t for t in _study(database, "k").trials if t.state.name == "RUNNING"]
    assert len(killed) == 1
    second = subprocess.run([sys.executable, "-m", "cogarch", *TUNE, *args, "--out",
                             str(tmp_path / "k2")], env=ENV, capture_output=True, text=True,
                            timeout=600)
    assert second.returncode == 0, second.stderr
    study = _study(database, "k")
    assert study.trials[killed[0].number].state.name == "FAIL"
    _one_study_of(study, 4)


def _exit_2_one_line(proc: subprocess.CompletedProcess[str], *expected: str) -> None:
    err = proc.stderr
    assert proc.returncode == 2, err
    assert err.count("\n") == 1 and err.startswith("error: "), err
    for text in ("Traceback", "sqlalche.me", "Background on this error", "http",
                 postgres_server.PASSWORD):
        assert text not in err, err
    for text in expected:
        assert text in err, err


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cogarch", *TUNE, "--trials", "1", *args],
                          env=ENV, capture_output=True, text=True, timeout=120)


def test_a_wrong_password_exits_2_without_showing_it(
    server: postgres_server.Server, tmp_path: Path
) -> None:
    url = server.url("postgres", password="not-the-password-42")
    _exit_2_one_line(_run("--storage", url, "--out", str(tmp_path / "w")),
                     "tuner:***@", "password authentication failed")
    assert "not-the-password-42" not in _run("--storage", url, "--out", str(tmp_path)).stderr
    assert not (tmp_path / "w" / "best.yaml").exists()


def test_a_database_of_another_program_is_refused_untouched(
    server: postgres_server.Server, database: str, tmp_path: Path
) -> None:
    name = database.split("@/")[1].split("?")[0]
    server.execute("CREATE TABLE accounts (id integer primary key, owner text)", name)
    _exit_2_one_line(_run("--storage", database, "--out", str(tmp_path / "o")),
                     "a database of another program (tables accounts)")
    import psycopg

    with psycopg.connect(host=str(server.socket_dir), dbname=name, user=postgres_server.USER,
                         password=postgres_server.PASSWORD) as conn:
        tables = [r[0] for r in conn.execute(
            "SELECT tablename FROM pg_tables WHERE schemaname = 'public'")]
    assert tables == ["accounts"]  # Optuna's tables were not added to it


def test_a_study_of_another_setup_and_a_missing_database_exit_2(
    server: postgres_server.Server, database: str, tmp_path: Path
) -> None:
    first = _run("--storage", database, "--study", "s", "--out", str(tmp_path / "s"))
    assert first.returncode == 0, first.stderr
    _exit_2_one_line(_run("--storage", database, "--study", "s", "--steps", "300", "--out",
                          str(tmp_path / "s")),
                     "a study of another setup: steps 200 (asked: 300)", "--study")
    _exit_2_one_line(_run("--storage", server.url("no_such_db"), "--out", str(tmp_path / "m")),
                     'database "no_such_db" does not exist')


@pytest.mark.parametrize(
    ("url", "expected"),
    [
        ("foo://tuner:hunter2secret@db.example/x", "unknown database dialect 'foo'"),
        ("postgresql://tuner:hunter2secret@127.0.0.1:1/x", "Connection refused"),
        ("postgresql://tuner:hunter2secret@h:port/x", "not a database URL"),
        ("mysql://tuner:hunter2secret@127.0.0.1:1/x", "not installed"),
    ],
)
def test_bad_storage_urls_exit_2_with_the_password_masked(
    url: str, expected: str, tmp_path: Path
) -> None:
    if expected == "Connection refused":  # the driver must be there to try the server
        pytest.importorskip("psycopg", reason="psycopg 3 is not installed (the postgres extra)")
    proc = _run("--storage", url, "--out", str(tmp_path / "u"))
    if "mysql" in url and "not installed" not in proc.stderr:
        pytest.skip("a MySQL driver is installed here")
    _exit_2_one_line(proc, expected)
    assert "hunter2secret" not in proc.stderr
    assert not (tmp_path / "u").exists()


def test_masked_hides_the_password_of_any_url() -> None:
    assert masked("postgresql://u:pw@h/db") == "postgresql://u:***@h/db"
    assert "pw" not in masked("weird://u:pw@")


def test_the_scheduler_of_a_cluster_needs_a_shared_storage(tmp_path: Path) -> None:
    _exit_2_one_line(_run("--backend", "dask", "--scheduler", "tcp://127.0.0.1:1",
                          "--out", str(tmp_path / "x")), "give --storage URL")
    _exit_2_one_line(_run("--study", "x", "--out", str(tmp_path / "x")), "--storage")


def test_opening_a_shared_study_twice_makes_one_defaults_trial(database: str) -> None:
    place = StudyPlace(Path("."), database, "twice")
    a = open_study(_setup(), place)
    b = open_study(_setup(), place)
    assert [t.user_attrs.get("defaults") for t in b.trials] == [True]
    assert a.user_attrs == b.user_attrs


@pytest.mark.slow
def test_a_folder_study_on_a_local_dask_cluster(tmp_path: Path) -> None:
    pytest.importorskip("distributed", reason="--backend dask needs the dask extra")
    proc = _tune("--trials", "5", "--backend", "dask", "--workers", "2",
                 "--out", str(tmp_path / "f"))
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    study = optuna.load_study(study_name="cogarch-tune",
                              storage=f"sqlite:///{tmp_path / 'f' / 'study.db'}")
    _one_study_of(study, 5)
    assert not (tmp_path / "f" / "study.lock").exists()


def test_best_only_on_a_study_that_does_not_exist_makes_nothing(tmp_path: Path) -> None:
    db = tmp_path / "shared.db"
    _exit_2_one_line(_run("--storage", f"sqlite:///{db}", "--best-only", "--out",
                          str(tmp_path / "b")), "no such study yet")
    _exit_2_one_line(_run("--best-only", "--out", str(tmp_path / "c")), "no such study yet")
    assert not (tmp_path / "c").exists() and not (tmp_path / "b").exists()
    assert optuna.get_all_study_summaries(f"sqlite:///{db}") == []


def test_the_floors_search_keeps_its_study_in_a_given_storage(tmp_path: Path) -> None:
    """What ``reproduce --storage`` passes to its studies: the study is in the storage, named
    after its folder, and the search's values are those of the folder's own database."""
    from cogarch.paper.floors import FloorSetup, search

    setup = FloorSetup(exact_levels=(2,), levels=(), seeds=1, search_steps=60)
    url = f"sqlite:///{tmp_path / 'shared.db'}"
    shared, made = search(setup, 2, tmp_path / "w" / "levels-2", url)
    local, _ = search(setup, 2, tmp_path / "local" / "levels-2")
    assert shared == local and made == len(setup.grid) * len(setup.search_seeds)
    names = [s.study_name for s in optuna.get_all_study_summaries(url)]
    assert names == ["reproduce-search-levels-2"]
    assert not (tmp_path / "w" / "levels-2" / "study.db").exists()


@pytest.mark.slow
def test_studies_run_as_tasks_on_a_dask_backend() -> None:
    """``reproduce --backend dask`` runs each whole study as a task on the cluster."""
    pytest.importorskip("distributed", reason="--backend dask needs the dask extra")
    from cogarch.experiments.backends import DaskBackend
    from cogarch.tuning.study import studies_in_processes

    calls = {n: (tuning_seeds, (n,)) for n in (1, 2, 3)}
    got = dict(studies_in_processes(calls, workers=1, backend=DaskBackend(None, workers=2)))
    assert got == {n: tuning_seeds(n) for n in (1, 2, 3)}
