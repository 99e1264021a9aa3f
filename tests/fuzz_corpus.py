"""Seeded mutation fuzzing of every reader: the only allowed failure is a CogarchError.

Seeds are real files (the shipped scenarios, a knowledge graph, a trace and a run file the tool
wrote); a mutation flips, inserts, deletes or duplicates bytes, or swaps in a hostile token
(huge numbers, NaN, deep nesting, escapes, rich markup, wrong types). :func:`mutate_for` adds
mutations that keep a file well-formed, which byte flips rarely do: trace lines reordered,
repeated or dropped; deep nesting inside a GEXF description's JSON; a duplicated JSON key;
huge digits in a GraphML integer; a run record changed and resealed (forged but valid).
:func:`special_files` are FIFOs, folders and links to ``/dev/zero`` for every path reader.
Used by tests/test_fuzz.py (a few hundred cases, seconds) and by ``python tests/fuzz.py`` (as
many as asked).
"""

from __future__ import annotations

import json
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cogarch.errors import CogarchError

ROOT = Path(__file__).resolve().parent.parent

TOKENS = [
    b"9" * 5000, b"1e400", b"-1e400", b".nan", b"NaN", b"Infinity", b".inf", b"-0", b"1:1:1:1",
    b"[" * 3000, b"{" * 3000, b"\x1b[31m", b"\x00", b"\xff\xfe", b'"\\ud800"', b"!!python/object",
    b"*a", b"&a", b"!!int ''", b"null", b"true", b"[]", b"{}", b'""', b"-1", b"0", b"2e9",
    b"'3'", b"\t", b"\r\n", b"---\n", b"<<: x", b"?", b"%YAML 1.1\n",
    b"<!DOCTYPE x [<!ENTITY e SYSTEM 'file:///etc/passwd'>]>",
    b"[/]", b"[bold]", b"[/bold]", b"[link=file:///x]",  # rich markup (printed as text)
]


def mutate(data: bytes, rng: random.Random, *, rounds: int = 3) -> bytes:
    """``data`` changed in 1 to ``rounds`` places."""
    buf = bytearray(data)
    for _ in range(rng.randint(1, rounds)):
        at = rng.randrange(len(buf) + 1)
        op = rng.randrange(6)
        if op == 0 and buf:
            buf[min(at, len(buf) - 1)] = rng.randrange(256)
        elif op == 1:
            buf[at:at] = bytes([rng.randrange(32, 127)])
        elif op == 2 and buf:
            del buf[at : at + rng.randint(1, 16)]
        elif op == 3 and buf:
            start = rng.randrange(len(buf))
            buf[at:at] = buf[start : start + rng.randint(1, 64)]
        else:
            token = rng.choice(TOKENS)
            end = at + (rng.randint(0, 12) if op == 4 else 0)
            buf[at:end] = token
    return bytes(buf)


def _lines(data: bytes, rng: random.Random) -> bytes:
    """A JSON-lines file with event lines swapped, repeated or dropped (the header kept)."""
    lines = data.split(b"\n")
    head, body = lines[:1], [ln for ln in lines[1:] if ln]
    if len(body) < 2:
        return data
    i, j = rng.sample(range(len(body)), 2)
    op = rng.randrange(3)
    if op == 0:
        body[i], body[j] = body[j], body[i]
    elif op == 1:
        body.insert(j, body[i])
    else:
        del body[i]
    return b"\n".join(head + body) + b"\n"


def _nested_description(data: bytes, rng: random.Random) -> bytes:
    """A GEXF whose ``<description>`` JSON nests thousands of levels deep."""
    start, end = data.find(b"<description>"), data.find(b"</description>")
    if start < 0 or end < 0:
        return data
    depth = rng.choice([50, 500, 5000])
    deep = b'{"format": "cogarch-concepts", "version": 1, "x": ' + b"[" * depth + b"]" * depth
    return data[: start + len(b"<description>")] + deep + b"}" + data[end:]


def _duplicate_key(data: bytes, rng: random.Random) -> bytes:
    """JSON with one ``"key": value,`` pair written twice (another value the second time)."""
    at = [i for i in range(len(data)) if data.startswith(b'": ', i)]
    if not at:
        return data
    colon = rng.choice(at)
    quote = data.rfind(b'"', 0, colon)
    key = data[quote : colon + 1]
    return data[:quote] + key + b": 0, " + data[quote:]


def _big_int_text(data: bytes, rng: random.Random) -> bytes:
    """GraphML or GEXF with an integer attribute's text hundreds of digits long (or a float)."""
    import re

    found = list(re.finditer(rb">(-?[0-9]+)<", data))
    if not found:
        return data
    m = rng.choice(found)
    value = rng.choice([b"9" * 400, b"1e300", b"3.0", b"-" + b"9" * 30])
    return data[: m.start(1)] + value + data[m.end(1) :]


def _forged_record(data: bytes, rng: random.Random) -> bytes:
    """A run record with one value changed and its checksum recomputed (forged, well-formed)."""
    from cogarch.run.record import seal

    record = json.loads(data)
    key = rng.choice(["tail_pain", "mean_pain", "graph", "pain_moving_average", "converged_at",
                      "learned_all_at", "threshold"])
    record[key] = rng.choice([None, 0, 0.0001, -1, [], 10**30, "x", {"nodes": 1}])
    return json.dumps(seal(record)).encode()


#: Reader -> its structure-keeping mutations (:func:`mutate_for` picks one half the time).
STRUCTURED: dict[str, list[Callable[[bytes, random.Random], bytes]]] = {
    "trace": [_lines, _duplicate_key],
    "graph-json": [_duplicate_key],
    "graph-gexf": [_nested_description, _big_int_text],
    "graph-graphml": [_big_int_text],
    "run-file": [_forged_record, _duplicate_key],
}


def mutate_for(reader: str, data: bytes, rng: random.Random) -> bytes:
    """A mutation of ``data`` for ``reader``: a structure-keeping one half the time."""
    kinds = STRUCTURED.get(reader)
    if kinds and rng.random() < 0.5:
        return rng.choice(kinds)(data, rng)
    return mutate(data, rng)


def _scenario(data: bytes, tmp: Path) -> None:
    from cogarch.agents import parameter_models
    from cogarch.scenario.loader import parse_scenario

    parse_scenario(data, source="fuzz.yaml", agent_models=parameter_models)


def _sweep(data: bytes, tmp: Path) -> None:
    from cogarch.experiments.sweepfile import parse_sweep

    parse_sweep(data, source="fuzz.yaml")


def _graph(suffix: str) -> Callable[[bytes, Path], None]:
    def read(data: bytes, tmp: Path) -> None:
        from cogarch.graphio import read_graph

        path = tmp / f"fuzz{suffix}"
        path.write_bytes(data)
        read_graph(path)

    return read


def _trace(data: bytes, tmp: Path) -> None:
    from cogarch.trace import read_trace

    path = tmp / "fuzz.jsonl"
    path.write_bytes(data)
    steps = [e.step for e in read_trace(path).events]
    assert steps == list(range(len(steps))), "a trace with steps out of order was accepted"


def _run_file(data: bytes, tmp: Path) -> None:
    from cogarch.experiments.records import check_record
    from cogarch.files.strictjson import loads_json

    task = _sample_task()
    record = loads_json(data, source="fuzz.json", error=_Bad)
    if check_record(record, task) is None:  # trusted: then at least whole and in range
        curve = record["pain_moving_average"]
        assert curve and curve[-1][0] == record["steps"], "a cut curve was trusted"


class _Bad(CogarchError):
    pass


_TASK: Any = None


def _sample_task() -> Any:
    global _TASK
    if _TASK is None:
        from cogarch.experiments.sweepfile import parse_sweep, plan

        _TASK = plan(parse_sweep("levels: [2]\nagents: [random]\nseeds: 1\nsteps: 50\n"))[0]
    return _TASK


def seeds(tmp: Path) -> dict[str, tuple[Callable[[bytes, Path], None], list[bytes]]]:
    """Reader name -> (reader, seed files)."""
    from cogarch.experiments.backends import SerialBackend
    from cogarch.experiments.sweep import run_sweep
    from cogarch.graphio import dumps_graph, read_graph
    from cogarch.run.loop import run
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.trace import TraceWriter

    scenarios = [p.read_bytes() for p in sorted((ROOT / "scenarios").glob("*.yaml"))]
    graph = read_graph(ROOT / "knowledge" / "paper-6.json")
    trace_path = tmp / "seed.jsonl"
    with TraceWriter(trace_path, {"scenario": "paper-2", "agent": "ml", "mode": "normal",
                                  "seed": 1, "steps": 30}) as emit:
        run(chain_scenario(2), "ml", steps=30, emit=emit)
    out = run_sweep([_sample_task()], backend=SerialBackend(), out_dir=tmp / "sweep")
    record = json.dumps(out.records[0]).encode()
    sweep = b"format: 1\nname: s\nlevels: [2, 3]\nmodes: [graded]\nagents: [ml, random]\nseeds: 2\n"
    return {
        "scenario": (_scenario, scenarios),
        "sweep": (_sweep, [sweep]),
        "graph-json": (_graph(".json"), [dumps_graph(graph, ".json").encode()]),
        "graph-graphml": (_graph(".graphml"), [dumps_graph(graph, ".graphml").encode()]),
        "graph-gexf": (_graph(".gexf"), [dumps_graph(graph, ".gexf").encode()]),
        "trace": (_trace, [trace_path.read_bytes()]),
        "run-file": (_run_file, [record]),
    }


def check(reader: Callable[[bytes, Path], None], data: bytes, tmp: Path) -> None:
    """Run ``reader`` on ``data``: success or a CogarchError; anything else propagates."""
    try:
        reader(data, tmp)
    except CogarchError as exc:
        text = str(exc)
        assert text and len(text) < 20_000, "error message empty or huge"
        assert "\x1b" not in text, "raw escape in an error message"


def special_files(tmp: Path) -> list[Path]:
    """FIFOs, folders and links to ``/dev/zero`` named like every reader's input."""
    import os

    tmp.mkdir(parents=True, exist_ok=True)
    out = []
    for suffix in (".yaml", ".json", ".graphml", ".gexf", ".jsonl", ".ck"):
        fifo, folder = tmp / f"fifo{suffix}", tmp / f"folder{suffix}"
        if not fifo.exists():
            os.mkfifo(fifo)
        folder.mkdir(exist_ok=True)
        out += [fifo, folder]
        if os.path.exists("/dev/zero"):
            zero = tmp / f"zero{suffix}"
            if not zero.is_symlink():
                zero.symlink_to("/dev/zero")
            out.append(zero)
    return out


def path_readers() -> dict[str, Callable[[Path], object]]:
    """Suffix -> a reader taking a path (what --scenario, --load-graph, trace show, --resume and
    sweep files go through)."""
    from cogarch.run.checkpoint import read_checkpoint
    from cogarch.experiments.sweepfile import load_sweep
    from cogarch.graphio import read_graph
    from cogarch.scenario.loader import load_scenario
    from cogarch.trace import read_trace
    from cogarch.trace.jsonl import open_trace

    def scenario_and_sweep(path: Path) -> None:
        for read in (load_scenario, load_sweep):
            try:
                read(path)
            except CogarchError:
                pass
        load_scenario(path)

    def trace(path: Path) -> None:
        try:
            list(open_trace(path)[1])
        except CogarchError:
            pass
        read_trace(path)

    return {
        ".yaml": scenario_and_sweep,
        ".json": read_graph,
        ".graphml": read_graph,
        ".gexf": read_graph,
        ".jsonl": trace,
        ".ck": lambda path: read_checkpoint(path, binding={}),
    }
