"""A study folder's files: the lock and the database are regular files or new paths, never
followed out of the folder; the lock is removed at the end; odd folders, old formats and
broken databases exit 2 with one line; a signal says what it stopped."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cli_helpers import cli

optuna = pytest.importorskip("optuna", reason="cogarch tune needs Optuna (the tune extra)")

ROOT = Path(__file__).resolve().parent.parent
ARGS = ["--trials", "1", "--steps", "100", "--seeds", "1", "-q"]


def _tune(out: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code, _, err = cli(["tune", "q", "paper-2", *ARGS, "--out", str(out)], capsys)
    return code, err


def _one_line(err: str) -> None:
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err and "sqlalche" not in err and "http" not in err, err


def test_the_lock_is_removed_when_the_study_ends(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _tune(tmp_path / "s", capsys)
    assert code == 0, err
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["best.yaml", "study.db"]


def test_a_lock_that_is_a_folder_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "s" / "study.lock").mkdir(parents=True)
    code, err = _tune(tmp_path / "s", capsys)
    assert code == 2 and "study.lock: is a folder" in err
    _one_line(err)


@pytest.mark.parametrize("kind", ["fifo", "device link", "dangling link", "link to a file"])
@pytest.mark.parametrize("name", ["study.lock", "study.db", "study.db-journal"])
def test_study_files_that_are_not_regular_files_exit_2(
    kind: str, name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "s"
    folder.mkdir()
    path = folder / name
    outside = tmp_path / "outside"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "device link":
        path.symlink_to("/dev/zero")
    elif kind == "dangling link":
        path.symlink_to(outside)
    else:
        outside.write_text("")
        path.symlink_to(outside)
    code, err = _tune(folder, capsys)
    assert code == 2, err
    assert name in err and ("FIFO" in err or "symbolic link" in err), err
    _one_line(err)
    if kind == "dangling link":
        assert not outside.exists()  # the link's target was never created
    if kind == "link to a file":
        assert outside.read_text() == ""
    assert not (folder / "best.yaml").exists()


def test_a_study_folder_that_is_a_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.tuning.study import TuneError, TuneSetup, run_study

    (tmp_path / "f").write_text("x")
    setup = TuneSetup("q", resolve_scenario("paper-2"), "graded", 100, (1001,))
    with pytest.raises(TuneError, match="not a folder"):
        run_study(setup, tmp_path / "f", trials=1)


@pytest.mark.slow
def test_reproduce_with_a_study_folder_that_is_a_file_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A6: WORK/tune/q-paper-2 a regular file: one line, exit 2 (no FileExistsError)."""
    work, docs = tmp_path / "w", tmp_path / "d"
    (work / "tune").mkdir(parents=True)
    (work / "tune" / "q-paper-2").write_text("not a folder\n")
    code, _, err = cli(["reproduce", "--levels", "2", "--steps", "100", "--seeds", "1",
                        "--rl-agents", "q", "--exact-levels", "none", "--surface-levels", "2",
                        "--surface-intervals", "50", "--surface-seeds", "1",
                        "--distractor-levels", "none", "--tune-levels", "2", "--tune-trials", "1",
                        "--tune-seeds", "1", "--calibration-levels", "none", "--workers", "1",
                        "--quiet", "--work", str(work), "--docs", str(docs)], capsys)
    assert code == 2, err
    assert "q-paper-2: not a folder" in err and "Traceback" not in err, err


def test_a_broken_database_says_so_without_sqlalchemys_text(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "study.db").write_text("not a database\n")
    code, err = _tune(tmp_path / "s", capsys)
    assert code == 2 and "study.db" in err and "file is not a database" in err
    _one_line(err)


def test_a_database_of_another_program_is_refused_untouched(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import sqlite3

    (tmp_path / "s").mkdir()
    db = tmp_path / "s" / "study.db"
    with sqlite3.connect(db) as conn:
        conn.execute("CREATE TABLE notes (body TEXT)")
    code, err = _tune(tmp_path / "s", capsys)
    assert code == 2 and "a database of another program (tables notes)" in err
    _one_line(err)
    with sqlite3.connect(db) as conn:
        tables = [r[0] for r in conn.execute("SELECT name FROM sqlite_master")]
    assert tables == ["notes"]


def test_a_study_of_an_older_format_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, err = _tune(tmp_path / "s", capsys)
    assert code == 0, err
    study = optuna.load_study(study_name="cogarch-tune",
                              storage=f"sqlite:///{tmp_path / 's' / 'study.db'}")
    study.set_user_attr("format", 2)
    code, err = _tune(tmp_path / "s", capsys)
    assert code == 2 and "a study of format 2" in err and "continues only format 3 or 4" in err
    assert "its place in the sequence" in err
    _one_line(err)


@pytest.mark.slow
def test_a_signal_that_stops_a_study_says_so(tmp_path: Path) -> None:
    out = tmp_path / "s"
    proc = subprocess.Popen(
        [sys.executable, "-m", "cogarch", "tune", "q", "paper-6", "--trials", "50", "--steps",
         "3000", "--seeds", "1", "-q", "--out", str(out)],
        env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True,
    )
    deadline = time.monotonic() + 120
    while not (out / "study.db").exists():
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.1)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "stopped by SIGTERM" in err and "rerun the same command" in err, err
    assert "Traceback" not in err
    assert not (out / "study.lock").exists()


def test_a_held_study_lock_refuses_a_second_holder_and_the_block_errors_pass(
    tmp_path: Path,
) -> None:
    from cogarch.errors import FieldError
    from cogarch.tuning.storage import TuneError, folder_lock

    with folder_lock(tmp_path):
        with pytest.raises(TuneError, match="another cogarch tune is running this study"):
            with folder_lock(tmp_path):
                pass
        assert (tmp_path / "study.lock").is_file()  # the refused one left the lock alone
    assert not (tmp_path / "study.lock").exists()
    # an error of the study itself is not taken for a refused lock
    with pytest.raises(FieldError, match="^steps: mine"):
        with folder_lock(tmp_path):
            raise FieldError("steps", "mine")
    assert not (tmp_path / "study.lock").exists()
