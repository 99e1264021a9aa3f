"""The Dask backend gives the local backend's results, against a LocalCluster started here."""

from __future__ import annotations

import sys

import pytest

from cogarch.cli.main import main
from cogarch.errors import UsageError
from cogarch.experiments.backends import DaskBackend, SerialBackend
from cogarch.experiments.sweep import run_sweep, summary_csv
from cogarch.experiments.sweepfile import override, plan
from cogarch.run.record import TIMING_KEYS

distributed = pytest.importorskip("distributed")

pytestmark = pytest.mark.dask  # every test here starts a Dask cluster


@pytest.fixture(scope="module")
def cluster():
    # One in-process worker thread keeps the test light on a shared 2-core machine.
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, protocol="tcp", dashboard_address=None
    ) as c:
        yield c


def small_tasks():
    return plan(
        override(
            None,
            levels=[2, 3],
            modes=["graded", "normal"],
            agents=["oracle", "random"],
            seeds=2,
            steps=500,
        )
    )


def test_dask_and_local_give_identical_results(cluster, tmp_path):
    tasks = small_tasks()
    local = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path / "local")
    dask = run_sweep(
        tasks, backend=DaskBackend(cluster.scheduler_address), out_dir=tmp_path / "dask"
    )
    strip = [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in local.records]
    assert [{k: v for k, v in r.items() if k not in TIMING_KEYS} for r in dask.records] == strip
    assert summary_csv(dask.records) == summary_csv(local.records)
    assert (tmp_path / "dask" / "summary.csv").read_text() == (
        tmp_path / "local" / "summary.csv"
    ).read_text()


def test_cli_sweep_on_the_cluster(cluster, tmp_path, capsys):
    old = sys.argv
    sys.argv = [
        "cogarch",
        "sweep",
        "--levels",
        "2",
        "--agents",
        "random",
        "--seeds",
        "2",
        "--steps",
        "300",
        "--backend",
        "dask",
        "--scheduler",
        cluster.scheduler_address,
        "--out",
        str(tmp_path / "o"),
    ]
    try:
        with pytest.raises(SystemExit) as done:
            main()
    finally:
        sys.argv = old
    out = capsys.readouterr().out
    assert done.value.code in (0, None)
    assert "2 run now" in out
    assert len(list((tmp_path / "o" / "runs").glob("*.json"))) == 2


def test_unreachable_scheduler_is_a_usage_error_quickly(tmp_path):
    with pytest.raises(UsageError, match="cannot reach a Dask scheduler within 1 s"):
        run_sweep(
            small_tasks(),
            backend=DaskBackend("tcp://127.0.0.1:9", timeout=1.0),
            out_dir=tmp_path / "never",
        )
    assert not (tmp_path / "never").exists()
