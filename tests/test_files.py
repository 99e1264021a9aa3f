"""Whole-or-nothing writes: the file appears only on success, with the usual mode."""

from __future__ import annotations

import contextlib
import os
import resource
import signal
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from cogarch.files.atomic import atomic_path, write_json_atomic, write_text_atomic
from cogarch.errors import OutputError
from cogarch.files.regular import read_utf8
from tests.cli_helpers import cli


def test_written_file_has_the_usual_mode_and_no_temporaries(tmp_path):
    target = tmp_path / "r.json"
    write_json_atomic(target, {"a": 1})
    assert target.read_text() == '{\n  "a": 1\n}\n'
    mask = os.umask(0o022)
    os.umask(mask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~mask
    assert list(tmp_path.iterdir()) == [target]


def test_failure_leaves_nothing_and_keeps_the_old_file(tmp_path):
    target = tmp_path / "r.txt"
    target.write_text("old")
    with pytest.raises(ValueError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise ValueError("boom")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


ROOT = Path(__file__).resolve().parent.parent
KNOWLEDGE = ROOT / "knowledge" / "paper-6.json"
SMALL_SWEEP = "levels: [2]\nmodes: [normal]\nagents: [oracle]\nseeds: 1\nsteps: 20\n"


class Hung(Exception):
    """The command under test blocked (the alarm went off)."""


@contextlib.contextmanager
def deadline(seconds: int) -> Iterator[None]:
    """Raise :class:`Hung` when the block takes longer than ``seconds`` (a blocked open)."""

    def fire(_signum: int, _frame: object) -> None:
        raise Hung(f"blocked for more than {seconds} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def special(tmp_path: Path, kind: str, suffix: str = ".json") -> Path:
    """A FIFO, a character device (like /dev/null: 1,3) or a folder, made under ``tmp_path``."""
    path = tmp_path / f"target-{kind}{suffix}"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device":
        try:
            os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        except (PermissionError, OSError) as exc:
            pytest.skip(f"cannot make a device node here: {exc}")
    else:
        path.mkdir()
    return path


def same_kind(path: Path, kind: str) -> bool:
    mode = os.lstat(path).st_mode
    return {"fifo": stat.S_ISFIFO, "device": stat.S_ISCHR, "folder": stat.S_ISDIR}[kind](mode)


def _cogarch_capped(args: list[str]) -> subprocess.CompletedProcess[str]:
    """``cogarch ARGS`` in a child limited to 1 GiB of address space and 60 s."""

    def limit() -> None:  # pragma: no cover - runs in the child
        resource.setrlimit(resource.RLIMIT_AS, (2**30 * 3, 2**30 * 3))

    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "cogarch", *args], capture_output=True, text=True, timeout=60,
        preexec_fn=limit, env=env,
    )


def _zero_size(st: os.stat_result) -> os.stat_result:
    fields = list(st)
    fields[stat.ST_SIZE] = 0
    return os.stat_result(fields)


@pytest.mark.parametrize("kind", ["fifo", "device", "folder"])
@pytest.mark.parametrize("flag", ["--out", "--save-graph", "--trace-file"])
def test_run_refuses_a_special_output_before_the_run(tmp_path, capsys, kind, flag):
    """Issue 25's attack, finding F1: only a regular file or a new path is ever replaced."""
    target = special(tmp_path, kind, ".jsonl" if flag == "--trace-file" else ".json")
    other = tmp_path / "other.json"
    args = ["run", "paper-6", "--steps", "20", "--quiet", flag, str(target)]
    if flag != "--out":
        args += ["--out", str(other)]
    with deadline(20):
        code, _, err = cli(args, capsys)
    assert code == 2, err
    assert err.startswith(f"error: {flag} ") and "Traceback" not in err
    assert "folder" in err if kind == "folder" else "not a regular file" in err
    assert same_kind(target, kind) and not other.exists()


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_graph_export_and_compare_plot_refuse_a_special_output(tmp_path, capsys, kind):
    """Issue 25's attack, finding F1: only a regular file or a new path is ever replaced."""
    target = special(tmp_path, kind)
    with deadline(20):
        code, _, err = cli(["graph", "export", str(KNOWLEDGE), str(target)], capsys)
    assert code == 2 and "not a regular file" in err and same_kind(target, kind)
    with deadline(20):
        code, _, err = cli(
            ["compare", "paper-6", "--agents", "oracle,random", "--seeds", "1", "--steps", "20",
             "--quiet", "--plot", str(target)],
            capsys,
        )
    assert code == 2 and "--plot" in err and same_kind(target, kind)


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_the_atomic_writer_never_renames_over_a_special_file(tmp_path, kind):
    """Issue 25's attack, finding F1: only a regular file or a new path is ever replaced."""
    target = special(tmp_path, kind)
    with pytest.raises(OutputError, match="not a regular file"):
        write_text_atomic(target, "x")
    assert same_kind(target, kind)
    assert not list(tmp_path.glob(".cogarch-*"))


def test_a_sweep_run_file_that_is_a_fifo_is_refused(tmp_path, capsys):
    """Issue 25's attack, finding F1: only a regular file or a new path is ever replaced."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    assert cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)[0] == 0
    run_file = next((out / "runs").glob("*.json"))
    run_file.unlink()
    os.mkfifo(run_file)
    with deadline(20):
        code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"],
                           capsys)
    assert code == 2 and "not a regular file" in err
    assert stat.S_ISFIFO(os.lstat(run_file).st_mode)


def test_a_regular_file_and_a_new_path_are_still_written(tmp_path, capsys):
    """Issue 25's attack, finding F1: only a regular file or a new path is ever replaced."""
    old, new = tmp_path / "old.json", tmp_path / "new.json"
    old.write_text("stale")
    for target in (old, new):
        assert cli(["run", "paper-6", "--steps", "20", "--quiet", "--out", str(target)],
                   capsys)[0] == 0
        assert target.read_text().startswith("{")


@pytest.mark.parametrize(
    "args",
    [
        ["validate", "{f}"],
        ["run", "{f}", "--steps", "10", "--quiet"],
        ["graph", "show", "{f}"],
        ["trace", "show", "{f}"],
        ["run", "paper-6", "--steps", "10", "--quiet", "--load-graph", "{f}"],
        ["run", "paper-6", "-a", "q", "--steps", "10", "--quiet", "--resume", "{f}"],
        ["sweep", "{f}", "--quiet", "--out", "{tmp}/o"],
    ],
    ids=["scenario", "run-scenario", "graph", "trace", "load-graph", "resume", "sweep-file"],
)
def test_a_fifo_as_input_exits_2_at_once(tmp_path, capsys, args):
    """Issue 25's attack, finding F15:
    only regular files are read; a FIFO is refused, never opened."""
    fifo = tmp_path / ("pipe.jsonl" if "trace" in args else "pipe.json")
    os.mkfifo(fifo)
    argv = [a.format(f=fifo, tmp=tmp_path) for a in args]
    with deadline(10):
        code, out, err = cli(argv, capsys)
    assert code == 2, (out, err)
    assert "not a regular file" in out + err and "Traceback" not in err


def test_a_fifo_as_a_sweep_manifest_exits_2_at_once(tmp_path, capsys):
    """Issue 25's attack, finding F15:
    only regular files are read; a FIFO is refused, never opened."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    (out / "runs").mkdir(parents=True)
    os.mkfifo(out / "manifest.json")
    with deadline(10):
        code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"],
                           capsys)
    assert code == 2 and "not a regular file" in err


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
@pytest.mark.parametrize(
    "args",
    [
        ["graph", "show", "{f}"],
        ["trace", "show", "{f}"],
        ["run", "paper-6", "-a", "q", "--steps", "10", "--quiet", "--resume", "{f}"],
    ],
    ids=["graph", "trace", "resume"],
)
def test_a_link_to_dev_zero_is_refused_not_read_until_memory_runs_out(tmp_path, args):
    """Issue 25's attack, finding F14: only regular files are read, with a cap on the bytes read."""
    link = tmp_path / "zero.json"
    link.symlink_to("/dev/zero")
    done = _cogarch_capped([a.format(f=link) for a in args])
    assert done.returncode == 2, done.stderr[-2000:]
    assert "not a regular file" in done.stderr and "Traceback" not in done.stderr


def test_the_cap_counts_bytes_read_not_the_reported_size(tmp_path, monkeypatch):
    """Issue 25's attack, finding F14: only regular files are read, with a cap on the bytes read."""
    big = tmp_path / "big.json"
    big.write_bytes(b" " * 2048)
    with pytest.raises(ValueError, match="larger than"):
        read_utf8(big, ValueError, max_bytes=1024)
    # st_size may say 0 (special files, /proc): the bytes read still count
    real_stat = os.stat
    monkeypatch.setattr(os, "fstat", lambda fd: _zero_size(real_stat(fd)))
    with pytest.raises(ValueError, match="larger than"):
        read_utf8(big, ValueError, max_bytes=1024)


def test_a_folder_named_like_a_temporary_does_not_break_a_rerun(tmp_path, capsys):
    """Issue 25's attack, finding F12: a folder named like a temporary in a sweep folder."""
    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL_SWEEP)
    out = tmp_path / "out"
    assert cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)[0] == 0
    stray = out / "runs" / ".cogarch-999999-dir"
    stray.mkdir()
    code, _, err = cli(["sweep", str(spec), "--out", str(out), "--quiet", "--workers", "1"], capsys)
    assert code == 0, err
    assert stray.is_dir()  # not ours to remove


def test_a_folder_lock_is_held_once_and_removed_at_the_end(tmp_path):
    """Issue 32: the sweep's lock (a regular file in the folder, gone when the holder ends)."""
    from cogarch.errors import FieldError
    from cogarch.files.lock import folder_lock

    with folder_lock(tmp_path, name="x.lock", field="out", busy="busy here"):
        assert (tmp_path / "x.lock").is_file()
        with pytest.raises(FieldError) as err:
            with folder_lock(tmp_path, name="x.lock", field="out", busy="busy here"):
                pass
        assert str(err.value) == f"out {tmp_path}: busy here"
    assert not (tmp_path / "x.lock").exists()
    with folder_lock(tmp_path, name="x.lock", field="out", busy="busy here"):
        pass  # free again


@pytest.mark.parametrize("kind", ["dangling symlink", "symlink to a file", "fifo", "folder"])
def test_a_folder_lock_is_never_followed_or_waited_on(tmp_path, kind):
    """A lock path that is not a regular file is refused; nothing outside the folder is made."""
    from cogarch.errors import FieldError
    from cogarch.files.lock import folder_lock

    path, outside = tmp_path / "x.lock", tmp_path / "outside" / "target"
    if kind == "dangling symlink":
        path.symlink_to(outside)
    elif kind == "symlink to a file":
        outside.parent.mkdir()
        outside.write_text("keep")
        path.symlink_to(outside)
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        path.mkdir()
    with pytest.raises(FieldError, match="x.lock is (a symlink|a FIFO|a folder)"):
        with folder_lock(tmp_path, name="x.lock", field="out", busy="busy"):
            pass
    assert not outside.exists() or outside.read_text() == "keep"
    assert path.is_symlink() or path.exists()  # left as it was, for the user to look at
