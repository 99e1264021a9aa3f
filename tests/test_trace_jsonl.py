"""Trace files: written only when the run finished, read back to the same events."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest
from trace_samples import falcon_event, ml_events

from cogarch.events import StepEvent
from cogarch.trace import TraceFileError, TraceWriter, read_trace
from cogarch.trace.jsonl import open_trace
from tests.cli_helpers import cli

HEADER = {"scenario": "paper-6", "agent": "ml", "mode": "graded", "seed": 1, "steps": 10}


def test_round_trip_gives_equal_events(tmp_path):
    path = tmp_path / "run.jsonl"
    events = [*ml_events(), replace(falcon_event(), step=len(ml_events()))]  # steps 0..6
    with TraceWriter(path, HEADER) as write:
        for e in events:
            write(e)
    trace = read_trace(path)
    assert trace.events == tuple(events)
    assert trace.header == {"format": "cogarch-trace", "version": 1, **HEADER}
    assert len(path.read_text(encoding="utf-8").splitlines()) == 1 + len(events)


def test_nothing_is_left_when_the_run_fails(tmp_path):
    path = tmp_path / "run.jsonl"
    with pytest.raises(RuntimeError), TraceWriter(path, HEADER) as write:
        write(ml_events()[0])
        raise RuntimeError("the run broke")
    assert list(tmp_path.iterdir()) == []


def test_the_file_appears_only_at_the_end(tmp_path):
    path = tmp_path / "run.jsonl"
    with TraceWriter(path, HEADER) as write:
        write(ml_events()[0])
        assert not path.exists()
    assert path.exists()


def _write(tmp_path, lines: list[str]):
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("lines", "message"),
    [
        ([], "empty file"),
        (["{oops"], ":1:2: not valid JSON"),
        (['{"format": "something"}'], ":1: not a cogarch trace"),
        (['{"format": "cogarch-trace", "version": 9}'], "trace version 9 is not supported"),
        (['{"format": "cogarch-trace", "version": 1}', "[]"], ":2: expected a JSON object"),
        (['{"format": "cogarch-trace", "version": 1}', '{"step": 0}'], ":2: not a step event"),
        (['{"format": "cogarch-trace", "version": 1}',
          json.dumps({**ml_events()[0].to_dict(), "colour": "red"})], ":2: not a step event"),
    ],
)
def test_bad_trace_files_name_file_and_line(tmp_path, lines, message):
    path = _write(tmp_path, lines) if lines else tmp_path / "t.jsonl"
    if not lines:
        path.write_bytes(b"")
    with pytest.raises(TraceFileError) as info:
        read_trace(path)
    assert str(info.value).startswith(str(path))
    assert message in str(info.value)


def test_not_utf8(tmp_path):
    path = tmp_path / "t.jsonl"
    path.write_bytes(b'{"format": "cogarch-trace\xff"}\n')
    with pytest.raises(TraceFileError, match="not UTF-8"):
        read_trace(path)


@pytest.mark.parametrize(
    ("cls", "said"),
    [("EmitsUnknownReason", "reason: Input should be 'planned'"),
     ("EmitsControlPlan", "holds control characters")],
)
def test_run_refuses_an_event_a_trace_reader_would_refuse(tmp_path, capsys, cls, said):
    """Issue 32 A8: the writer checks each line as the reader does; nothing is written."""
    from cli_helpers import cli

    name = f"tests.plugins.broken:{cls}"
    out = tmp_path / "t.jsonl"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", "--quiet",
                        "--trace-file", str(out)], capsys)
    assert code == 2, err
    assert err.startswith("error: agent 'broken' emitted an event at step 0 that a trace "
                          "cannot hold") and said in err, err
    assert "Traceback" not in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("shown", [["--trace"], ["--trace-level", "events"], ["--live"]])
@pytest.mark.parametrize("cls", ["EmitsUnknownReason", "EmitsControlPlan"])
def test_a_printed_trace_refuses_what_a_trace_file_refuses(capsys, shown, cls):
    """The printed trace and the dashboard show a plug-in's event only as a trace file could
    hold it: a bad one is the same one line, exit 2 (a why of 5 was a traceback)."""
    from cli_helpers import cli

    name = f"tests.plugins.broken:{cls}"
    code, _, err = cli(["run", "paper-6", "--agent", name, "--steps", "20", *shown], capsys)
    assert code == 2, err
    assert "error: agent 'broken' emitted an event at step 0 that a trace cannot hold" in err
    assert "Traceback" not in err


def test_a_line_the_writer_writes_is_one_the_reader_reads(tmp_path):
    """The shared check: what passes at write time reads back (bidi and non-ASCII escaped)."""
    from cogarch.trace.jsonl import TraceLineError, event_of_line

    good = StepEvent(step=0, agent="ml", action="Eat@Food", reason="planned", outcome="café")
    assert event_of_line(json.dumps(good.to_dict())) == good
    for bad in ("\u202eevil", "\x1b[31m", "\x85"):
        with pytest.raises(TraceLineError, match="control characters"):
            event_of_line(json.dumps(replace(good, outcome=bad).to_dict()))
    with pytest.raises(TraceLineError, match="too large"):
        event_of_line(json.dumps(replace(good, extra={"n": 2**70}).to_dict()))


@pytest.mark.parametrize(
    ("header", "said"),
    [({"colour": "red"}, "colour: Extra inputs are not permitted"),
     ({"mode": "weird"}, "mode: Input should be 'normal', 'graded' or '\\?'"),
     ],
)
def test_a_header_with_unknown_keys_or_a_bad_mode_is_refused(tmp_path, header, said):
    """Issue 32 A11: the header is checked as strictly as the lines."""
    path = tmp_path / "t.jsonl"
    path.write_text(json.dumps({"format": "cogarch-trace", "version": 1, **HEADER, **header})
                    + "\n")
    with pytest.raises(TraceFileError, match=f":1: bad trace header: {said}"):
        read_trace(path)


def test_a_trace_with_more_steps_than_its_header_says_is_refused(tmp_path):
    """Issue 32 A11: ``steps: 2`` in a 3-step trace is not "3 traced of 2"."""
    path = tmp_path / "t.jsonl"
    events = [StepEvent(step=i, agent="ml", action="Eat@Food") for i in range(3)]
    path.write_text("\n".join(
        [json.dumps({"format": "cogarch-trace", "version": 1, **HEADER, "steps": 2})]
        + [json.dumps(e.to_dict()) for e in events]) + "\n")
    with pytest.raises(TraceFileError, match=r":4: step 2, but the header says the run had 2 "
                       r"steps \(0 to 1\)"):
        read_trace(path)
    header, it = open_trace(path)
    assert [e.step for _, e in zip(range(2), it, strict=False)] == [0, 1]  # no error before step 2


def test_a_partial_trace_that_is_a_symlink_is_refused_not_written_through(tmp_path):
    """Issue 32: a checkpointed run's ``.partial`` trace is never followed out of place."""
    from cogarch.errors import OutputError

    target = tmp_path / "elsewhere.txt"
    target.write_text("precious\n")
    partial = tmp_path / "t.jsonl.partial"
    partial.symlink_to(target)
    with pytest.raises(OutputError, match="is a symlink"):
        with TraceWriter(tmp_path / "t.jsonl", HEADER, partial=partial):
            pass
    assert target.read_text() == "precious\n" and partial.is_symlink()
    assert not (tmp_path / "t.jsonl").exists()


ROOT = Path(__file__).resolve().parent.parent
KNOWLEDGE = ROOT / "knowledge" / "paper-6.json"


@pytest.fixture
def five_steps(tmp_path, capsys) -> list[str]:
    """The lines of a 5-step trace: the header, then steps 0..4 (its record line left off)."""
    lines = _five_step_trace(tmp_path, capsys)
    assert lines[-1].startswith('{"record":')
    return lines[:-1]


def _five_step_trace(tmp_path: Path, capsys) -> list[str]:
    """The lines of a 5-step trace as the run writes it: header, steps 0..4, record."""
    trace = tmp_path / "five.jsonl"
    assert cli(["run", "paper-6", "--steps", "5", "--quiet", "--trace-file", str(trace)],
               capsys)[0] == 0
    return trace.read_text().splitlines()


def _peak_of_trace_show(trace: Path, *flags: str) -> int:
    """Peak resident memory (bytes) of ``cogarch trace show TRACE FLAGS`` in a fresh process."""
    probe = (
        "import resource, runpy, sys\n"
        "sys.argv = ['cogarch', 'trace', 'show', *sys.argv[1:]]\n"
        "try:\n    runpy.run_module('cogarch', run_name='__main__')\n"
        "except SystemExit as e:\n    assert not e.code, e.code\n"
        "sys.stderr.write(str(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe, str(trace), *flags],
        env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=600,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )
    return int(done.stderr.strip().splitlines()[-1])


@pytest.mark.parametrize(
    ("order", "args", "said"),
    [
        ([0, 2, 1, 3, 4], [], "step 2 where step 1 belongs"),
        ([0, 1, 1, 2, 3, 4], [], "step 1 where step 2 belongs"),
        ([0, 4, 1, 2, 3], ["--steps", "0:4"], "step 4 where step 1 belongs"),
        ([1, 2, 3, 4], [], "step 1 where step 0 belongs"),
    ],
    ids=["swapped", "repeated", "window", "no-step-0"],
)
def test_a_trace_with_steps_out_of_order_or_repeated_is_refused(
    tmp_path, capsys, five_steps, order, args, said
):
    """Issue 25's attack, finding F5: trace steps in order, each once; no duplicate JSON keys."""
    path = tmp_path / "bad.jsonl"
    path.write_text("\n".join([five_steps[0], *(five_steps[1 + i] for i in order)]) + "\n")
    code, _, err = cli(["trace", "show", str(path), *args], capsys)
    assert code == 2, err
    assert said in err and "bad.jsonl:" in err


def test_duplicate_keys_are_refused_in_trace_lines_graphs_and_json(tmp_path, capsys,
                                                                       five_steps):
    """Issue 25's attack, finding F5: trace steps in order, each once; no duplicate JSON keys."""
    from cogarch.files.strictjson import loads_json

    with pytest.raises(ValueError, match="'a' appears twice"):
        loads_json('{"b": {"a": 1, "a": 2}}', source="x.json", error=ValueError)
    header = five_steps[0].replace('"seed":', '"seed": 9, "seed":')
    event = five_steps[1].replace('"step":0', '"step":3,"step":0')
    assert header != five_steps[0] and event != five_steps[1]
    for lines in ([header, *five_steps[1:]], [five_steps[0], event, *five_steps[2:]]):
        path = tmp_path / "dup.jsonl"
        path.write_text("\n".join(lines) + "\n")
        code, _, err = cli(["trace", "show", str(path)], capsys)
        assert code == 2 and "appears twice" in err, err
    graph = tmp_path / "dup.json"
    graph.write_text(KNOWLEDGE.read_text().replace('"seed": 1,', '"seed": 1, "seed": 2,', 1))
    code, _, err = cli(["graph", "show", str(graph)], capsys)
    assert code == 2 and "'seed' appears twice" in err


@pytest.mark.parametrize("seed", ['"x"', "-1", "1.5", "true"])
def test_a_trace_header_with_a_wrong_typed_field_is_an_error(tmp_path, capsys, five_steps,
                                                                 seed):
    """Issue 25's attack, finding F11: a trace header's fields have their types."""
    header = json.loads(five_steps[0])
    path = tmp_path / "h.jsonl"
    text = json.dumps(header).replace(f'"seed": {header["seed"]}', f'"seed": {seed}')
    path.write_text("\n".join([text, *five_steps[1:]]) + "\n")
    code, _, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2, err
    assert "h.jsonl:1: bad trace header: seed" in err and "Traceback" not in err


def test_the_trace_writer_stops_at_the_readers_cap(tmp_path, capsys, monkeypatch):
    """Issue 25's attack, finding F6:
    trace views stream in bounded memory; the writer stops at the readers' cap."""
    import cogarch.trace.jsonl as jsonl

    small = tmp_path / "small.jsonl"
    assert cli(["run", "paper-6", "--steps", "30", "--quiet", "--trace-file", str(small)],
               capsys)[0] == 0
    size = small.stat().st_size
    monkeypatch.setattr(jsonl, "MAX_TRACE_BYTES", size)  # exactly this file: still written
    again = tmp_path / "again.jsonl"
    assert cli(["run", "paper-6", "--steps", "30", "--quiet", "--trace-file", str(again)],
               capsys)[0] == 0
    assert again.read_bytes() == small.read_bytes()
    assert cli(["trace", "show", str(again)], capsys)[0] == 0  # and read
    big = tmp_path / "big.jsonl"
    code, _, err = cli(["run", "paper-6", "--steps", "31", "--quiet", "--trace-file", str(big)],
                       capsys)
    assert code == 2 and "the trace would be larger than" in err, err
    assert not big.exists() and not list(tmp_path.glob(".cogarch-*"))


def test_a_whole_trace_view_checks_every_line_before_printing(tmp_path, capsys, five_steps):
    """Issue 25's attack, finding F6:
    trace views stream in bounded memory; the writer stops at the readers' cap."""
    path = tmp_path / "t.jsonl"
    path.write_text("\n".join([*five_steps, '{"step": "x"}']) + "\n")
    code, out, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2 and "t.jsonl:7: not a step event" in err
    assert out == ""  # nothing printed before the error


@pytest.mark.slow
def test_a_trace_view_holds_far_less_than_the_file_in_memory(tmp_path, capsys):
    """Issue 25's attack, finding F6:
    trace views stream in bounded memory; the writer stops at the readers' cap."""
    small, trace = tmp_path / "small.jsonl", tmp_path / "long.jsonl"
    for path, steps in ((small, "10"), (trace, "25000")):
        assert cli(["run", "paper-6", "--steps", steps, "--quiet", "--trace-file", str(path)],
                   capsys)[0] == 0
    size = trace.stat().st_size
    assert size > 10 * 2**20
    baseline = _peak_of_trace_show(small, "--events")
    peak = _peak_of_trace_show(trace, "--events")  # reads every line, prints a few
    # before: about 3.8 times the file on top of the interpreter
    assert peak - baseline < size // 2, f"{(peak - baseline) / 2**20:.0f} MB more for " \
        f"a {size / 2**20:.0f} MB file"


def test_the_trace_writer_checks_every_event_by_default(tmp_path):
    """A library caller's writer refuses what a reader would refuse, and writes nothing."""
    from cogarch.errors import AgentError

    path = tmp_path / "t.jsonl"
    bad = StepEvent(step=0, agent="mine", action="Eat@Food", reason="because")  # type: ignore[arg-type]
    with pytest.raises(AgentError, match="agent 'mine' emitted an event at step 0 that a trace "
                       "cannot hold: not a step event: reason"):
        with TraceWriter(path, HEADER) as write:
            write(bad)
    assert list(tmp_path.iterdir()) == []


def test_a_run_s_trace_ends_with_its_record_without_timing(tmp_path, capsys):
    from cogarch.trace.jsonl import count_events, read_trace

    lines = _five_step_trace(tmp_path, capsys)
    out = tmp_path / "r.json"
    trace = tmp_path / "t.jsonl"
    assert cli(["run", "paper-6", "--steps", "5", "--quiet", "--trace-file", str(trace),
                "--out", str(out)], capsys)[0] == 0
    assert trace.read_text().splitlines() == lines  # the same run, the same bytes
    record = json.loads(out.read_text())
    read = read_trace(trace)
    assert len(read.events) == 5 and count_events(trace) == 5
    assert read.record == {k: v for k, v in record.items()
                           if k not in ("steps_per_second", "elapsed_seconds")}
    code, shown, err = cli(["trace", "show", str(trace)], capsys)
    assert code == 0 and "step 4" in shown and '"record"' not in shown, err


def _record_cases() -> list:
    def drop(key):
        return lambda r: {k: v for k, v in r.items() if k != key}

    return [
        pytest.param(lambda r: {**r, "tail_pain": -1.0}, "bad run record: tail_pain",
                     id="negative-tail"),
        pytest.param(lambda r: {**r, "mode": "sideways"}, "bad run record: mode", id="mode"),
        pytest.param(drop("agent"), "bad run record: agent: Field required", id="no-agent"),
        pytest.param(lambda r: {**r, "elapsed_seconds": 0.1}, "bad run record: "
                     "elapsed_seconds: a trace's record holds no timing", id="timed"),
        pytest.param(lambda r: {**r, "steps": 6},
                     "bad run record: a run of 6 steps, but the trace holds 5",
                     id="wrong-length"),
        pytest.param(lambda r: [r], "bad run record: expected a JSON object", id="a-list"),
    ]


@pytest.mark.parametrize(("change", "said"), _record_cases())
def test_a_malformed_record_line_is_refused_naming_it(tmp_path, capsys, change, said):
    lines = _five_step_trace(tmp_path, capsys)
    record = json.loads(lines[-1])["record"]
    path = tmp_path / "bad.jsonl"
    path.write_text("\n".join([*lines[:-1], json.dumps({"record": change(record)})]) + "\n")
    code, out, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2 and f"bad.jsonl:7: {said}" in err, err
    assert out == "" and "Traceback" not in err


@pytest.mark.parametrize(
    ("arrange", "said"),
    [
        (lambda ls: [*ls, ls[1]], "bad.jsonl:8: a line after the run's record"),
        (lambda ls: [*ls[:-1], ls[-1], ls[-1]], "bad.jsonl:8: a line after the run's record"),
        (lambda ls: [*ls[:3], ls[-1], *ls[3:-1]], "bad.jsonl:4: bad run record: a run of 5 "
         "steps, but the trace holds 2"),
        (lambda ls: [*ls[:-1], ls[-1][:-1] + ', "more": 1}'], "bad.jsonl:7: not a record line"),
    ],
    ids=["event-after", "two-records", "record-in-the-middle", "another-key"],
)
def test_the_record_must_be_the_trace_s_one_last_line(tmp_path, capsys, arrange, said):
    lines = _five_step_trace(tmp_path, capsys)
    path = tmp_path / "bad.jsonl"
    path.write_text("\n".join(arrange(lines)) + "\n")
    code, _, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2 and said in err, err
