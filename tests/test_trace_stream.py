"""``trace show --steps A:B`` streams the file: the same output, and nothing past B is parsed."""

from __future__ import annotations

import pytest
from cli_helpers import cli

from cogarch.trace import TraceFileError, read_trace
from cogarch.trace.jsonl import count_events, open_trace

@pytest.fixture(scope="module")
def trace_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("trace") / "run.jsonl"
    from cogarch.run.loop import run_spec
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.trace.jsonl import TraceWriter

    sc = resolve_scenario("paper-6")
    spec = RunSpec.build(sc, agent="ml", steps=600)
    header = {"scenario": sc.name, "agent": "ml", "mode": spec.mode, "seed": spec.seed,
              "steps": spec.steps}
    with TraceWriter(path, header) as writer:
        run_spec(spec, scenario=sc, emit=writer)
    return path


def _whole(path, capsys, flags):
    """What ``trace show`` printed before streaming: the whole file read, then filtered."""
    import cogarch.cli.trace_cmd  # noqa: F401 (registers the command)
    from cogarch.cli.common import console
    from cogarch.trace import TracePrinter, parse_window

    trace = read_trace(path)
    h = trace.header
    console.print(
        f"trace of {h.get('agent', '?')} on {h.get('scenario', '?')} "
        f"({h.get('mode', '?')}, seed {h.get('seed', '?')}): {len(trace.events):,} steps",
        style="dim",
        highlight=False,
    )
    window = parse_window(flags[flags.index("--steps") + 1])
    printer = TracePrinter(console, level="events" if "--events" in flags else "all",
                           window=window)
    for event in trace.events:
        printer(event)
    return capsys.readouterr().out


@pytest.mark.parametrize(
    "flags",
    [["--steps", "0:10"], ["--steps", "100:130"], ["--steps", ":5"], ["--steps", "590:700"],
     ["--steps", "0:1"], ["--events", "--steps", "20:400"]],
)
def test_a_window_prints_what_reading_the_whole_file_did(trace_file, capsys, flags):
    code, out, err = cli(["trace", "show", str(trace_file), *flags], capsys)
    assert code == 0, err
    assert out == _whole(trace_file, capsys, flags)


def test_nothing_after_the_window_is_parsed(trace_file, tmp_path, capsys):
    lines = trace_file.read_text().splitlines(keepends=True)
    damaged = tmp_path / "damaged.jsonl"
    damaged.write_text("".join(lines[:21]) + '{"step": "not a number"}\n' * 1000)
    code, out, _ = cli(["trace", "show", str(damaged), "--steps", "0:20"], capsys)
    assert code == 0 and "step 19" in out  # the bad lines after step 19 were never parsed
    code, _, err = cli(["trace", "show", str(damaged)], capsys)
    assert code == 2 and "damaged.jsonl:22: not a step event" in err


def test_events_are_read_one_line_at_a_time(trace_file):
    header, events = open_trace(trace_file)
    assert header["steps"] == 600
    assert next(events).step == 0 and next(events).step == 1  # lazily, in order


@pytest.mark.parametrize(
    "body",
    [
        "{h}\n{e}\n{e}\n",
        "{h}\r\n{e}\r\n\r\n{e}",
        "{h}\n\n  \n{e}\n",
        "{h}",
        "",
    ],
)
def test_the_count_is_read_traces(tmp_path, trace_file, body):
    first, event = trace_file.read_text().splitlines()[:2]
    path = tmp_path / "t.jsonl"
    path.write_bytes(body.format(h=first, e=event).encode())
    try:
        expected = len(read_trace(path).events)
    except TraceFileError:
        with pytest.raises(TraceFileError):  # at the header, or when the events reach it
            list(open_trace(path)[1])
        return
    assert count_events(path) == expected
    assert len(list(open_trace(path)[1])) == expected


def test_bad_utf8_is_reported_at_the_same_offset(tmp_path, trace_file):
    first, event = trace_file.read_text().splitlines()[:2]
    path = tmp_path / "t.jsonl"
    path.write_bytes((first + "\n" + event + "\n").encode() + b'{"x": "\xff"}\n')
    with pytest.raises(TraceFileError) as whole:
        read_trace(path)
    with pytest.raises(TraceFileError) as streamed:
        count_events(path)
    assert str(whole.value) == str(streamed.value)
