"""Outputs: strict JSON, distinct files, every OSError an exit 2 naming the file; trusted resume."""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path

import pytest

from cogarch.errors import OutputError, UsageError
from cogarch.experiments.backends import SerialBackend
from cogarch.experiments.records import check_record
from cogarch.run.record import seal
from cogarch.experiments.sweep import run_sweep, summary_csv
from cogarch.experiments.sweepfile import parse_sweep, plan
from cogarch.files.atomic import write_json_atomic
from tests.cli_helpers import cli

SMALL = "levels: [2]\nmodes: [normal]\nagents: [oracle, random]\nseeds: 2\nsteps: 200\n"


def leftovers(folder: Path) -> list[Path]:
    return list(folder.rglob(".cogarch-*"))


# --- strict JSON ------------------------------------------------------------------------------


def test_non_finite_numbers_are_refused_by_json_writers_and_nothing_is_left(tmp_path):
    target = tmp_path / "r.json"
    for value in (float("nan"), float("inf"), -float("inf")):
        with pytest.raises(OutputError, match="strict JSON"):
            write_json_atomic(target, {"tail_pain": value})
    assert not target.exists() and not leftovers(tmp_path)


def test_result_and_trace_files_are_strict_json(tmp_path, capsys):
    out, trace = tmp_path / "r.json", tmp_path / "t.jsonl"
    code, _, _ = cli(
        ["run", "paper-6", "--steps", "30", "--quiet", "--out", str(out),
         "--trace-file", str(trace)],
        capsys,
    )
    assert code == 0

    def refuse(token: str) -> None:
        raise AssertionError(f"non-standard JSON constant {token}")

    json.loads(out.read_text(), parse_constant=refuse)
    for line in trace.read_text().splitlines():
        json.loads(line, parse_constant=refuse)


# --- one file, one output ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "flags",
    [
        ["--out", "{x}", "--save-graph", "{x}"],
        ["--out", "{d}/./t.jsonl", "--trace-file", "{d}/t.jsonl"],
    ],
)
def test_two_outputs_naming_the_same_file_is_an_error(tmp_path, capsys, flags):
    x = tmp_path / "same.json"
    argv = [f.format(x=x, d=tmp_path) for f in flags]
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", *argv], capsys)
    assert code == 2 and "both name" in err
    assert not x.exists()


def test_outputs_that_are_one_file_through_a_link_are_an_error(tmp_path, capsys):
    x = tmp_path / "graph.json"
    x.write_text("{}")
    (tmp_path / "link.json").symlink_to(x)
    code, _, err = cli(
        ["run", "paper-6", "--steps", "20", "--quiet", "--out", str(tmp_path / "link.json"),
         "--save-graph", str(x)],
        capsys,
    )
    assert code == 2 and "both name" in err


# --- OSError on output: exit 2 with the path and the reason -----------------------------------


def disk_full(*_args, **_kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("flag", ["--out", "--save-graph"])
def test_disk_full_on_a_result_file_is_exit_2_with_path_and_reason(
    tmp_path, capsys, monkeypatch, flag
):
    target = tmp_path / "x.json"
    monkeypatch.setattr("cogarch.files.atomic.os.replace", disk_full)
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", flag, str(target)], capsys)
    assert code == 2
    assert f"cannot write {target}: No space left on device" in err
    assert not target.exists() and not leftovers(tmp_path)


def test_disk_full_while_writing_a_trace_is_exit_2(tmp_path, capsys):
    # /dev/full fails every write with ENOSPC, like a full disk.
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    from cogarch.trace.jsonl import TraceWriter

    target = tmp_path / "t.jsonl"
    writer = TraceWriter(target, {"steps": 1})
    with pytest.raises(OutputError, match=f"cannot write {target}"):
        with writer:
            writer._fh = open("/dev/full", "w", buffering=1, encoding="utf-8")  # noqa: SIM115
            writer._write("{}")
    assert not target.exists() and not leftovers(tmp_path)


def test_output_folder_removed_mid_run_is_exit_2(tmp_path, capsys, monkeypatch):
    folder = tmp_path / "gone"
    folder.mkdir()
    target = folder / "r.json"
    import cogarch.run.loop

    real = cogarch.run.loop.score

    def vanish(**kwargs):
        for f in folder.iterdir():
            f.unlink()
        folder.rmdir()
        return real(**kwargs)

    monkeypatch.setattr(cogarch.run.loop, "score", vanish)
    code, _, err = cli(["run", "paper-6", "--steps", "20", "--quiet", "--out", str(target)], capsys)
    assert code == 2 and f"cannot write {target}" in err


def test_disk_full_in_a_sweep_is_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("cogarch.files.atomic.os.replace", disk_full)
    code, _, err = cli(
        ["sweep", "--levels", "2", "--agents", "random", "--seeds", "1", "--steps", "20",
         "--out", str(tmp_path / "s"), "--quiet"],
        capsys,
    )
    assert code == 2 and "No space left on device" in err


# --- resume trusts a run file only after a full check -----------------------------------------


@pytest.fixture
def finished(tmp_path):
    tasks = plan(parse_sweep(SMALL))
    out = tmp_path / "sweep"
    first = run_sweep(tasks, backend=SerialBackend(), out_dir=out)
    return tasks, out, (out / "summary.csv").read_text(), first


def resume(tasks, out):
    notes: list[str] = []
    outcome = run_sweep(tasks, backend=SerialBackend(), out_dir=out, on_note=notes.append)
    return outcome, notes


@pytest.mark.parametrize(
    ("edit", "why"),
    [
        (lambda r: {**r, "tail_pain": 12345.0}, "checksum does not match"),
        (lambda r: {**r, "learned_all_at": "banana"}, "learned_all_at"),
        (lambda r: {"run_id": r["run_id"]}, "Field required"),
        (lambda r: {**r, "graph": "zzz"}, "graph"),
        (lambda r: {**r, "tail_pain": None}, "tail_pain"),
        (lambda r: {**r, "seed": r["seed"] + 1}, "seed is"),
        (lambda r: {**r, "version": "0.0.1"}, "version is"),
        (lambda r: {k: v for k, v in r.items() if k != "checksum"}, "checksum"),
    ],
)
def test_resume_redoes_a_run_file_that_fails_the_check_with_a_note(finished, edit, why):
    tasks, out, summary, _ = finished
    path = out / "runs" / f"{tasks[1].run_id}.json"
    path.write_text(json.dumps(edit(json.loads(path.read_text()))))
    outcome, notes = resume(tasks, out)
    assert outcome.ran == 1 and outcome.skipped == len(tasks) - 1
    assert len(notes) == 1 and str(path) in notes[0] and why in notes[0]
    assert (out / "summary.csv").read_text() == summary
    assert check_record(json.loads(path.read_text()), tasks[1]) is None


@pytest.mark.parametrize(
    "content", ["[" * 100_000 + "]" * 100_000, "not json", "\xff", "", "[1, 2]"]
)
def test_resume_redoes_unreadable_run_files(finished, content):
    tasks, out, summary, _ = finished
    path = out / "runs" / f"{tasks[0].run_id}.json"
    path.write_bytes(content.encode("utf-8", "surrogateescape") if content != "\xff" else b"\xff")
    outcome, notes = resume(tasks, out)
    assert outcome.ran == 1 and len(notes) == 1
    assert (out / "summary.csv").read_text() == summary


def test_a_run_file_that_is_a_folder_is_exit_2(finished, capsys):
    tasks, out, _, _ = finished
    path = out / "runs" / f"{tasks[0].run_id}.json"
    path.unlink()
    path.mkdir()
    with pytest.raises(UsageError, match="is a folder"):
        resume(tasks, out)


@pytest.mark.parametrize(
    "content", ["garbage", "[]", '{"kind": "other"}', '{"kind": "cogarch-sweep", "runs": 3}']
)
def test_a_garbage_manifest_has_its_own_message(finished, content):
    tasks, out, _, _ = finished
    (out / "manifest.json").write_text(content)
    with pytest.raises(UsageError, match="manifest.json is damaged or foreign") as info:
        resume(tasks, out)
    assert "different sweep" not in str(info.value)


def test_the_checksum_ignores_timing_and_covers_everything_else(finished):
    tasks, out, _, first = finished
    record = first.records[0]
    assert record == seal({**record, "elapsed_seconds": 99.0, "steps_per_second": 1.0}) | {
        "elapsed_seconds": record["elapsed_seconds"],
        "steps_per_second": record["steps_per_second"],
    }
    assert seal({**record, "mean_pain": 0.5})["checksum"] != record["checksum"]
    assert summary_csv(first.records).count("\n") == len(tasks) + 1


@pytest.mark.parametrize("key", ["tail_pain", "mean_pain", "curve"])
def test_a_resealed_record_with_pain_above_the_cap_is_redone(finished, key):
    """Issue 32: ``tail_pain`` 123 with a fresh checksum passed, though the cap (1.0 in paper-2:
    one pain of max 1) makes it impossible."""
    tasks, out, summary, _ = finished
    path = out / "runs" / f"{tasks[1].run_id}.json"
    record = json.loads(path.read_text())
    if key == "curve":
        record["pain_moving_average"][0][1] = 123.0
    else:
        record[key] = 123.0
    assert check_record(record, tasks[1]).startswith("checksum")  # caught by the seal alone
    path.write_text(json.dumps(seal(record)))
    assert "above the pain cap of the run's scenario (1, " in check_record(seal(record), tasks[1])
    outcome, notes = resume(tasks, out)
    assert outcome.ran == 1 and len(notes) == 1 and "above the pain cap" in notes[0]
    assert (out / "summary.csv").read_text() == summary
