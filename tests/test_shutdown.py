"""Clean shutdown: SIGTERM/SIGHUP like Ctrl-C, workers end with the parent, no stale temporaries."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_helpers import reaped

from cogarch.files.atomic import TEMP_PREFIX, write_text_atomic

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}


def wait_for(predicate, timeout: float = 60.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_stops_a_run_like_ctrl_c_and_removes_its_temporaries(tmp_path, sig):
    trace = tmp_path / "t.jsonl"
    with reaped(subprocess.Popen(
        [sys.executable, "-m", "cogarch", "run", "paper-6", "--steps", "5000000", "--quiet",
         "--trace-file", str(trace)],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )) as proc:
        assert wait_for(lambda: any(tmp_path.glob(TEMP_PREFIX + "*"))), "no temporary appeared"
        proc.send_signal(sig)
        assert proc.wait(timeout=60) == 128 + sig
    assert b"Traceback" not in proc.stderr.read()  # type: ignore[union-attr]
    assert list(tmp_path.iterdir()) == []


def test_stale_temporaries_of_dead_processes_are_removed_by_the_next_write(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f"{TEMP_PREFIX}{dead.pid}-abc.json"
    live = tmp_path / f"{TEMP_PREFIX}{os.getpid()}-xyz.json"
    other = tmp_path / "keep.json"
    for p in (stale, live, other):
        p.write_text("x")
    write_text_atomic(tmp_path / "out.txt", "hello")
    assert not stale.exists() and live.exists() and other.exists()


def children_of(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_sweep_workers_end_when_the_parent_is_killed(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "cogarch", "sweep", "--levels", "3", "--agents", "random",
         "--seeds", "4", "--steps", "3000000", "--workers", "2", "--quiet",
         "--out", str(tmp_path / "s")],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    assert wait_for(lambda: len(children_of(proc.pid)) >= 3, 120), "the workers did not start"
    workers = children_of(proc.pid)  # two workers and multiprocessing's resource tracker
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)

    def gone(pid: int) -> bool:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return True
        return state == "Z"

    assert wait_for(lambda: all(gone(p) for p in workers), timeout=30), "workers outlived it"


SWALLOWED = """
import os, signal, sys, time
from cogarch.cli import main as m
signal.signal(signal.SIGTERM, m._terminate)
sys.unraisablehook = m._quiet_unraisable

class Swallow:
    def __del__(self):  # an exception raised in here is printed and dropped by Python
        os.kill(os.getpid(), signal.SIGTERM)
        for _ in range(10_000):
            pass

try:
    Swallow()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        pass
    sys.exit(0)  # the stop request was lost
except m.Terminated as exc:
    m._stop_reraising()
    sys.exit(128 + exc.signum)
"""


def test_a_stop_request_python_drops_is_raised_again():
    # The signal's exception is raised inside __del__, where Python drops it (as some C paths
    # drop one raised in an isinstance check made by C code): the run must stop all the same.
    proc = subprocess.run([sys.executable, "-c", SWALLOWED], env=ENV, capture_output=True,
                          timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr.decode()[-2000:]
    assert b"Traceback" not in proc.stderr  # the dropped one is not printed either


def test_a_temporary_cut_short_while_being_set_up_is_removed(tmp_path):
    from cogarch.files.atomic import PendingFile, remove_pending_temporaries

    pending = PendingFile(tmp_path / "out.json")  # a stop request before its writer's with-block
    assert pending.tmp.exists()
    remove_pending_temporaries()  # what main() does on SIGTERM, SIGHUP and Ctrl-C
    assert list(tmp_path.iterdir()) == []


def _sweep_in_flight(tmp_path: Path) -> tuple[subprocess.Popen[str], Path]:
    """A sweep of one long run (minutes) and one short one on 2 workers, once the short one is
    on disk; the long run is then in flight."""
    import time

    text = (ROOT / "scenarios" / "paper-6.yaml").read_text()
    for name, steps in (("long", 20_000_000), ("short", 300)):
        body = re.sub(r"(?m)^steps: .*$", f"steps: {steps}", text)
        (tmp_path / f"{name}.yaml").write_text(re.sub(r"(?m)^name: .*$", f"name: {name}", body))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cogarch", "sweep", "--scenarios",
         f"{tmp_path / 'long.yaml'},{tmp_path / 'short.yaml'}", "--agents", "ml",
         "--seeds", "1", "--workers", "2", "--quiet", "--out", str(out)],
        env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    deadline_at = time.monotonic() + 120
    while not list((out / "runs").glob("*.json")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline_at, "the short run did not finish"
        time.sleep(0.2)
    time.sleep(1.0)  # the long runs are well under way
    return proc, out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sig", "group"),
    [(signal.SIGTERM, False), (signal.SIGINT, False), (signal.SIGHUP, True)],
    ids=["term-pid", "int-pid", "hup-group"],
)
def test_a_signal_stops_a_sweep_within_2_s_keeping_finished_runs(tmp_path, sig, group):
    """Issue 25's attack, finding F16:
    a signal to a sweep's own PID stops its workers at once, finished runs kept."""
    import time

    proc, out = _sweep_in_flight(tmp_path)
    kept = sorted(p.name for p in (out / "runs").glob("*.json"))
    start = time.monotonic()
    if group:
        os.killpg(proc.pid, sig)
    else:
        os.kill(proc.pid, sig)
    try:
        _, err = proc.communicate(timeout=30)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    took = time.monotonic() - start
    assert proc.returncode == 128 + sig, err
    assert took < 2.5, f"took {took:.1f} s"
    assert "Traceback" not in err and "KeyError" not in err, err
    assert sorted(p.name for p in (out / "runs").glob("*.json")) == kept
    assert not list(out.rglob(".cogarch-*"))


def test_a_signal_that_stops_a_sweep_says_what_was_kept(tmp_path):
    """Issue 32: a stopped sweep printed nothing; it now says how many runs are kept and how to
    go on, and leaves no lock behind."""
    out = tmp_path / "sweep"
    with reaped(subprocess.Popen(
        [sys.executable, "-m", "cogarch", "sweep", "--levels", "3", "--agents", "random",
         "--seeds", "200", "--steps", "20000", "--workers", "1", "--quiet", "--out", str(out)],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )) as proc:
        assert wait_for(lambda: any((out / "runs").glob("*.json"))), "no run finished"
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    err = proc.stderr.read().decode()  # type: ignore[union-attr]
    kept = len(list((out / "runs").glob("*.json")))
    assert f"stopped: {kept:,} of 200 runs are finished and kept in {out}; run the same " \
           "command again to resume" in err, err
    assert "Traceback" not in err and not (out / "sweep.lock").exists()


def test_a_stopped_command_skips_the_last_garbage_collection(tmp_path):
    """Issue 32: ``reproduce`` took 3 s to exit on a signal, walking its heap in the
    interpreter's last collection; a stopped command freezes the heap first (exit handlers
    still run: this one reports it)."""
    code = (
        "import atexit, gc, sys\n"
        "atexit.register(lambda: print('frozen', gc.get_freeze_count() > 0, flush=True))\n"
        f"sys.argv = ['cogarch', 'run', 'paper-6', '--steps', '5000000', '--quiet',"
        f" '--trace-file', {str(tmp_path / 't.jsonl')!r}]\n"
        "from cogarch.cli.main import main\n"
        "main()\n"
    )
    with reaped(subprocess.Popen([sys.executable, "-c", code], env=ENV,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE)) as proc:
        assert wait_for(lambda: any(tmp_path.glob(TEMP_PREFIX + "*"))), "the run did not start"
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    assert proc.stdout.read().decode().strip() == "frozen True"  # type: ignore[union-attr]
    assert list(tmp_path.iterdir()) == []


REPLACED = """
import os, signal, sys
from cogarch.cli import main as m

def library_cleanup():
    # optuna's _run_trial: SIGTERM lands in the try, and its finally reads a name the try never
    # bound, so an UnboundLocalError replaces the stop request.
    try:
        os.kill(os.getpid(), signal.SIGTERM)
        state = 1
    finally:
        if state == 1:
            pass

class Command:  # the root command, reduced to the library call
    def __call__(self, **kwargs):
        library_cleanup()

m.typer.main.get_command = lambda app: Command()
import cogarch.cli.helptext as h
h.tidy_help = lambda command: None
m.main()
"""


def test_a_stop_a_library_replaces_with_its_own_error_still_stops_cleanly():
    """CI, stop 34: SIGTERM landed in optuna's commit of a trial's state and optuna's finally
    raised UnboundLocalError instead; the process printed a traceback and was then killed by
    the re-raise timer (exit -14). The stop is in the error's context: exit 143, no traceback."""
    proc = subprocess.run([sys.executable, "-c", REPLACED], env=ENV, capture_output=True,
                          timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr.decode()[-2000:]
    assert b"Traceback" not in proc.stderr


def test_an_error_unrelated_to_a_stop_keeps_its_traceback():
    from cogarch.cli.main import stop_signal

    try:
        try:
            raise ValueError("first")
        finally:
            None.missing  # type: ignore[attr-defined]  # noqa: B018
    except AttributeError as exc:
        assert stop_signal(exc) is None
