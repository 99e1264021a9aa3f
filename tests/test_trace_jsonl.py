"""Trace files: written only when the run finished, read back to the same events."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from trace_samples import falcon_event, ml_events

from cogarch.trace import TraceFileError, TraceWriter, read_trace

HEADER = {"scenario": "paper-6", "agent": "ml", "mode": "graded", "seed": 1, "steps": 5}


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
