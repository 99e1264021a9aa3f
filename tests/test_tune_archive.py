"""A study written to its archive and rebuilt from it goes on as the archived one would have."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest
from cli_helpers import cli, reaped

optuna = pytest.importorskip("optuna", reason="cogarch tune needs Optuna (the tune extra)")

from cogarch.scenario.builtin import resolve_scenario  # noqa: E402
from cogarch.tuning.archive import (  # noqa: E402
    load_studies,
    read_archive,
    save_studies,
    write_archive,
)
from cogarch.tuning.study import TuneError, TuneSetup, run_study, sequence, tally  # noqa: E402

SETUP = TuneSetup("q", resolve_scenario("paper-3"), "graded", 300, (1001,))


def _path(study: optuna.Study) -> list[tuple[str, dict, float | None, dict]]:
    return [(t.state.name, t.params, t.value, t.intermediate_values) for t in sequence(study)]


def test_a_rebuilt_study_continues_as_the_uninterrupted_one(tmp_path: Path) -> None:
    whole = run_study(SETUP, tmp_path / "whole", trials=8)
    cut = run_study(SETUP, tmp_path / "cut", trials=4)
    archive = tmp_path / "cut.jsonl.gz"
    assert write_archive(cut, archive) == len(cut.trials)
    rebuilt = read_archive(archive, tmp_path / "rebuilt")
    assert _path(rebuilt) == _path(cut)
    assert rebuilt.user_attrs == cut.user_attrs
    assert [t.system_attrs for t in rebuilt.trials] == [t.system_attrs for t in cut.trials]
    assert [t.datetime_start for t in rebuilt.trials] == [t.datetime_start for t in cut.trials]
    went_on = run_study(SETUP, tmp_path / "rebuilt", trials=8)  # cogarch accepts it as its own
    assert tally(went_on) == tally(whole) and tally(went_on).runs >= 8
    assert _path(went_on) == _path(whole)
    assert tally(whole).pruned > 0  # the pruner's inputs (intermediate values) came along


def test_the_archive_is_the_same_bytes_for_the_same_study(tmp_path: Path) -> None:
    study = run_study(SETUP, tmp_path / "s", trials=3)
    a, b, c = tmp_path / "a.gz", tmp_path / "b.gz", tmp_path / "c.gz"
    write_archive(study, a)
    write_archive(study, b)
    write_archive(read_archive(a, tmp_path / "again"), c)
    assert a.read_bytes() == b.read_bytes() == c.read_bytes()
    head = json.loads(gzip.decompress(a.read_bytes()).decode().splitlines()[0])
    assert head["kind"] == "cogarch-study-archive" and head["user_attrs"]["format"]


def test_only_the_named_folders_are_rebuilt_and_a_built_one_is_left(tmp_path: Path) -> None:
    """What contest_studies.py relies on when another process runs the other studies."""
    work, archives = tmp_path / "work", tmp_path / "archives"
    for name, trials in (("a", 2), ("b", 3)):
        run_study(SETUP, work / "tune" / name, trials=trials)
    written = save_studies([work / "tune" / "a", work / "tune" / "b"], root=work, to=archives)
    assert sorted(p.name for p in written) == ["a.jsonl.gz", "b.jsonl.gz"]
    fresh = tmp_path / "fresh"
    assert load_studies(archives, root=fresh, only=[fresh / "tune" / "b"]) == [fresh / "tune" / "b"]
    assert not (fresh / "tune" / "a").exists()
    assert tally(read_archive(archives / "tune" / "b.jsonl.gz", tmp_path / "check")) == \
        tally(optuna.load_study(study_name=None,
                                storage=f"sqlite:///{fresh / 'tune' / 'b' / 'study.db'}"))
    # a folder that holds its study already is left as it is; the others are rebuilt
    assert load_studies(archives, root=fresh) == [fresh / "tune" / "a"]


def _write_lines(path: Path, lines: list[str]) -> None:
    path.write_bytes(gzip.compress("".join(x + "\n" for x in lines).encode()))


def test_bad_archives_are_refused_and_leave_no_study(tmp_path: Path) -> None:
    good = tmp_path / "good.gz"
    write_archive(run_study(SETUP, tmp_path / "s", trials=2), good)
    lines = gzip.decompress(good.read_bytes()).decode().splitlines()

    plain = tmp_path / "plain.jsonl"
    plain.write_text("\n".join(lines))
    with pytest.raises(TuneError, match="plain.jsonl: not a gzip"):
        read_archive(plain, tmp_path / "out1")

    broken = tmp_path / "broken.gz"
    _write_lines(broken, [lines[0], lines[1], "{not json"])
    with pytest.raises(TuneError, match=r"broken.gz: line 3, column 2: not JSON"):
        read_archive(broken, tmp_path / "out2")

    trial = json.loads(lines[1])
    trial["state"] = "COMPLETE"
    trial["value"] = None  # a completed trial without a value
    invalid = tmp_path / "invalid.gz"
    _write_lines(invalid, [lines[0], json.dumps(trial)])
    with pytest.raises(TuneError, match="invalid.gz: line 2"):
        read_archive(invalid, tmp_path / "out3")

    other = tmp_path / "other.gz"
    _write_lines(other, ['{"kind": "something else"}'])
    with pytest.raises(TuneError, match="other.gz: line 1: not a cogarch study archive"):
        read_archive(other, tmp_path / "out4")

    with pytest.raises(TuneError, match="no such study archive"):
        read_archive(tmp_path / "missing.gz", tmp_path / "out5")
    for k in range(1, 6):
        assert not (tmp_path / f"out{k}" / "study.db").exists()

    with pytest.raises(TuneError, match="a study is there already"):
        read_archive(good, tmp_path / "s")


def _small(trials: int) -> list[str]:
    """A reproduction of 2 levels whose contest tunes every learner with ``trials`` trials."""
    return ["reproduce", "--levels", "2", "--steps", "100", "--seeds", "1", "--rl-agents", "q",
            "--exact-levels", "none", "--surface-levels", "2", "--surface-intervals", "50",
            "--surface-seeds", "1", "--distractor-levels", "none", "--tune-levels", "2",
            "--tune-trials", str(trials), "--tune-seeds", "1", "--calibration-levels", "none",
            "--budgets", "none", "--experience", "none", "--workers", "1"]


SMALL = _small(2)


@pytest.mark.slow
def test_reproduce_keeps_its_studies_in_archives_and_rebuilds_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--studies``: a reproduction archives the studies it ran; on a work folder without
    them (another machine), it rebuilds them and runs no trial again."""
    import shutil

    archives = tmp_path / "studies"
    where = ["--docs", str(tmp_path / "d"), "--tuned-params", str(tmp_path / "k"),
             "--studies", str(archives)]
    code, _, err = cli([*SMALL, *where, "--work", str(tmp_path / "w")], capsys)
    assert code == 0, err
    files = sorted(p.relative_to(archives).as_posix() for p in archives.rglob("*.jsonl.gz"))
    assert "tune/q-paper-2.jsonl.gz" in files and "tune/ml_paper-paper-2.jsonl.gz" in files
    before = {f: _path(read_archive(archives / f, tmp_path / "copy" / f)) for f in files}
    shutil.rmtree(tmp_path / "w")
    stamps = {f: (archives / f).stat().st_mtime_ns for f in files}
    code, _, err = cli([*SMALL, *where, "--work", str(tmp_path / "w")], capsys)
    assert code == 0, err
    assert f"rebuilt the study {tmp_path / 'w' / 'tune' / 'q-paper-2'}" in err
    for f in files:
        folder = tmp_path / "w" / f.removesuffix(".jsonl.gz")
        study = optuna.load_study(study_name="cogarch-tune",
                                  storage=f"sqlite:///{folder / 'study.db'}")
        assert _path(study) == before[f], f  # no trial ran again, none was lost
        assert (archives / f).stat().st_mtime_ns == stamps[f]  # nothing new to archive


def _completed(db: Path) -> int:
    import sqlite3

    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1) as conn:
            query = "SELECT count(*) FROM trials WHERE state = 'COMPLETE'"
            return int(conn.execute(query).fetchone()[0])
    except sqlite3.Error:  # not made yet, or being written
        return 0


@pytest.mark.slow
def test_a_stopped_reproduce_archives_the_studies_it_was_running(tmp_path: Path) -> None:
    """SIGTERM in the middle of the contest's studies: exit 143, and the archive of the study
    in flight holds at least the trials it had completed (what the next machine goes on from)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    root = Path(__file__).resolve().parent.parent
    env = {**os.environ, "PYTHONPATH": str(root)}
    argv = _small(400)
    work, archives = tmp_path / "w", tmp_path / "studies"
    db = work / "tune" / "ml_paper-paper-2" / "study.db"
    with reaped(subprocess.Popen(
        [sys.executable, "-m", "cogarch", *argv, "--quiet", "--docs", str(tmp_path / "d"),
         "--tuned-params", str(tmp_path / "k"), "--studies", str(archives),
         "--work", str(work)],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)) as proc:
        deadline = time.monotonic() + 300
        while _completed(db) < 3:
            assert proc.poll() is None, proc.stderr.read().decode()  # type: ignore[union-attr]
            assert time.monotonic() < deadline, "no study completed 3 trials in 300 s"
            time.sleep(0.1)
        seen = _completed(db)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=60) == 128 + signal.SIGTERM
    err = proc.stderr.read().decode()  # type: ignore[union-attr]
    assert "Traceback" not in err, err
    archive = archives / "tune" / "ml_paper-paper-2.jsonl.gz"
    rebuilt = read_archive(archive, tmp_path / "rebuilt")
    assert sum(t.state.name == "COMPLETE" for t in rebuilt.trials) >= seen
    assert tally(rebuilt).completed < 400  # it was stopped, not finished
