"""Resume: a sweep stopped half-way, then restarted, redoes no finished run and ends equal."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cogarch.experiments.backends import LocalBackend, SerialBackend
from cogarch.experiments.sweep import run_sweep, summary_csv
from cogarch.experiments.sweepfile import override, plan
from tests.cli_helpers import cli

ROOT = Path(__file__).resolve().parent.parent
#: Random runs of this length take about a quarter of a second each: long enough to kill mid-sweep.
FLAGS = [
    "--levels",
    "3",
    "--modes",
    "graded,normal",
    "--agents",
    "random",
    "--seeds",
    "3",
    "--steps",
    "50000",
]


def spec_tasks():
    return plan(
        override(
            None, levels=[3], modes=["graded", "normal"], agents=["random"], seeds=3, steps=50_000
        )
    )


class Stop(Exception):
    pass


@pytest.mark.slow
def test_sweep_killed_half_way_resumes_without_redoing_finished_runs(tmp_path):
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "cogarch",
            "sweep",
            *FLAGS,
            "--workers",
            "1",
            "--quiet",
            "--out",
            str(out),
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    runs = out / "runs"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if runs.is_dir() and len(list(runs.glob("*.json"))) >= 2:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the sweep finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    finished = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in runs.glob("*.json")}
    tasks = spec_tasks()
    assert 2 <= len(finished) < len(tasks)
    assert not (out / "summary.csv").exists()

    skipped: list[str] = []
    resumed = run_sweep(
        tasks,
        backend=SerialBackend(),
        out_dir=out,
        on_result=lambda t, r, was_skipped: was_skipped and skipped.append(t.run_id),
    )
    assert sorted(f"{s}.json" for s in skipped) == sorted(finished)
    assert resumed.ran == len(tasks) - len(finished)
    assert {
        n: (p.stat().st_mtime_ns, p.read_bytes()) for n in finished if (p := runs / n)
    } == finished

    whole = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path / "whole")
    assert (out / "summary.csv").read_text() == (tmp_path / "whole" / "summary.csv").read_text()
    assert summary_csv(resumed.records) == summary_csv(whole.records)


@pytest.mark.slow
def test_sweep_interrupted_on_a_pool_resumes_to_the_same_summary(tmp_path):
    tasks = plan(override(None, levels=[2, 3], agents=["oracle", "random"], seeds=3, steps=2000))
    count = 0

    def stop_after_five(task, record, skipped):
        nonlocal count
        count += 1
        if count == 5:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(tasks, backend=LocalBackend(2), out_dir=tmp_path / "a", on_result=stop_after_five)
    kept = sorted(p.stem for p in (tmp_path / "a" / "runs").glob("*.json"))
    # runs in flight (at most 2 x workers) may finish, and are kept, before the pool stops
    assert 5 <= len(kept) <= 5 + 3 < len(tasks)
    resumed = run_sweep(tasks, backend=LocalBackend(2), out_dir=tmp_path / "a")
    assert resumed.skipped == len(kept) and resumed.ran == len(tasks) - len(kept)
    whole = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path / "b")
    assert summary_csv(resumed.records) == summary_csv(whole.records)


SMALL_SWEEP = "levels: [2]\nmodes: [normal]\nagents: [oracle]\nseeds: 1\nsteps: 20\n"


def test_a_record_with_an_emptied_curve_is_redone_even_when_resealed(tmp_path, capsys):
    """Issue 25's attack, finding F4:
    what a sweep record's checksum guards against, said and checked."""
    from cogarch.run.record import seal

    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    assert cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)[0] == 0
    run_file = next((out / "runs").glob("*.json"))
    record = json.loads(run_file.read_text())
    record["pain_moving_average"] = []
    run_file.write_text(json.dumps(seal(record)))  # a recomputed checksum
    code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)
    assert code == 0
    assert "redoing this run: pain_moving_average does not end" in err
    assert json.loads(run_file.read_text())["pain_moving_average"]


def test_the_records_docstring_says_the_checksum_is_no_signature():
    """Issue 25's attack, finding F4:
    what a sweep record's checksum guards against, said and checked."""
    from cogarch.experiments import records

    doc = " ".join((records.__doc__ or "").split())
    assert "hand-made ``tail_pain``) or a damaged copy is noticed" not in doc
    assert "It is not a signature" in doc and "whoever can write the sweep folder" in doc
