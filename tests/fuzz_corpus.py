"""Seeded mutation fuzzing of every reader: the only allowed failure is a CogarchError.

Seeds are real files (the shipped scenarios, a knowledge graph, a trace and a run file the tool
wrote); a mutation flips, inserts, deletes or duplicates bytes, or swaps in a hostile token
(huge numbers, NaN, deep nesting, escapes, wrong types). Used by tests/test_fuzz.py (a few
hundred cases, seconds) and by ``python tests/fuzz.py`` (as many as asked).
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
    read_trace(path)


def _run_file(data: bytes, tmp: Path) -> None:
    from cogarch.experiments.records import check_record
    from cogarch.files import loads_json

    task = _sample_task()
    record = loads_json(data, source="fuzz.json", error=_Bad)
    check_record(record, task)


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
    from cogarch.runner import run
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
