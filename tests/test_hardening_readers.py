"""Readers of trace, graph, run and sweep files: every bad file an exit 2 naming file and line.

Each case is one an attack run found raising a traceback (exit 1) instead.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from trace_samples import ml_events

from cogarch.errors import GraphFileError, ScenarioError
from cogarch.experiments.sweepfile import load_sweep
from cogarch.files.strictjson import loads_json
from cogarch.graphio import read_graph
from cogarch.trace import TraceFileError, TraceWriter, read_trace
from tests.cli_helpers import cli

HEADER = {"scenario": "paper-6", "agent": "ml", "mode": "graded", "seed": 1, "steps": 5}
KNOWLEDGE = Path(__file__).resolve().parent.parent / "knowledge" / "paper-6.json"


def trace_lines(tmp_path: Path) -> list[dict]:
    path = tmp_path / "good.jsonl"
    with TraceWriter(path, HEADER) as write:
        for e in ml_events():
            write(e)
    return [json.loads(line) for line in path.read_text().splitlines()]


def set_at(data, path, value):
    for key in path[:-1]:
        data = data[key]
    data[path[-1]] = value


DEEP = "[" * 5000 + "]" * 5000

TRACE_CASES = {
    "step_text": (2, ["step"], "1"),
    "step_float": (2, ["step"], 1.5),
    "step_negative": (2, ["step"], -1),
    "action_number": (2, ["action"], 3),
    "reason_unknown": (2, ["reason"], "because"),
    "reason_list": (2, ["reason"], ["planned"]),
    "pain_value_text": (3, ["pains", 0, "value"], "0.5"),
    "pain_value_nan": (3, ["pains", 0, "value"], "NaN"),
    "pain_value_inf": (3, ["pains", 0, "value"], "1e999"),
    "pain_name_number": (3, ["pains", 0, "name"], 7),
    "pain_primitive_text": (3, ["pains", 0, "primitive"], "yes"),
    "pains_object": (3, ["pains"], {}),
    "plan_entry_number": (4, ["plan", 0], 1),
    "learned_kind_unknown": (3, ["learned", 0, "kind"], "epiphany"),
    "learned_value_text": (3, ["learned", 0, "value"], "high"),
    "learned_entry_list": (3, ["learned", 0], [1, 2]),
    "winner_number": (4, ["winner"], 5),
    "q_values_malformed": (2, ["q_values"], [["a"]]),
    "extra_deep": (2, ["extra"], "DEEP"),
    "action_escape": (2, ["action"], "\x1b]0;pwned\x07Eat@Food"),
    "unknown_field": (2, ["colour"], "red"),
    "header_seed_5000_digits": (1, ["seed"], "BIG"),
    "header_agent_list": (1, ["agent"], ["ml"]),
    "header_steps_text": (1, ["steps"], "5"),
}


@pytest.mark.parametrize("case", sorted(TRACE_CASES))
def test_a_damaged_trace_is_exit_2_with_file_and_line(tmp_path, capsys, case):
    line_no, where, value = TRACE_CASES[case]
    lines = trace_lines(tmp_path)
    texts = [json.dumps(d) for d in lines]
    marker = "__VALUE__"
    set_at(lines[line_no - 1], where, marker)
    raw = {"DEEP": DEEP, "BIG": "9" * 5000, "NaN": "NaN", "1e999": "1e999"}
    token = raw[value] if isinstance(value, str) and value in raw else json.dumps(value)
    texts[line_no - 1] = json.dumps(lines[line_no - 1]).replace(json.dumps(marker), token)
    path = tmp_path / "bad.jsonl"
    path.write_text("\n".join(texts) + "\n", encoding="utf-8")
    with pytest.raises(TraceFileError) as info:
        read_trace(path)
    assert str(info.value).startswith(f"{path}:{line_no}")
    code, _, err = cli(["trace", "show", str(path)], capsys)
    assert code == 2 and "Traceback" not in err and "\x1b" not in err


def test_a_trace_of_the_tools_own_run_reads_back(tmp_path, capsys):
    path = tmp_path / "t.jsonl"
    argv = ["run", "paper-6", "--steps", "40", "--quiet", "--trace-file", str(path)]
    assert cli(argv, capsys)[0] == 0
    code, out, _ = cli(["trace", "show", str(path), "--steps", "0:3"], capsys)
    assert code == 0 and "40 steps" in out


def graph_json() -> dict:
    return json.loads(KNOWLEDGE.read_text())


GRAPH_CASES = {
    "edge_source_list": lambda d: set_at(d, ["edges", 0, "source"], ["pain:hunger"]),
    "edge_target_dict": lambda d: set_at(d, ["edges", 0, "target"], {"id": 1}),
    "tries_beyond_float": lambda d: set_at(d, ["edges", 0, "tries"], "1e400"),
    "tries_5000_digits": lambda d: set_at(d, ["edges", 0, "tries"], "9" * 5000),
    "deep_attribute": lambda d: set_at(d, ["graph", "note"], "DEEP"),
}


@pytest.mark.parametrize("case", sorted(GRAPH_CASES))
def test_a_damaged_graph_json_is_exit_2(tmp_path, capsys, case):
    data = graph_json()
    GRAPH_CASES[case](data)
    text = json.dumps(data)
    text = text.replace('"DEEP"', DEEP).replace('"' + "9" * 5000 + '"', "9" * 5000)
    text = text.replace('"1e400"', "1e400")
    path = tmp_path / "g.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(GraphFileError):
        read_graph(path)
    for argv in (["graph", "show", str(path)], ["graph", "check", str(path), "paper-6"]):
        code, _, err = cli(argv, capsys)
        assert code == 2 and str(path) in err


def test_strict_json_reader_bounds_nesting_numbers_and_text():
    for text, why in [
        (DEEP, "1:202: not valid JSON: nested too deeply"),
        ("[" + "9" * 5000 + "]", "not valid JSON: number too long or too large"),
        ("[1e400]", "beyond the floating-point range"),
        ("[NaN]", "not valid JSON"),
        ('["\\ud800"]', "not valid JSON"),
        ("[" + str(2**64) + "]", "an integer is too large"),
    ]:
        with pytest.raises(ValueError, match=why):
            loads_json(text, source="f", error=ValueError)
    assert loads_json('{"a": [1, 2.5, "x", null, true]}', source="f", error=ValueError) == {
        "a": [1, 2.5, "x", None, True]
    }


def test_a_sweep_file_is_read_with_the_scenario_loaders_bounds(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("levels: [2]\nagents: [random]\nseeds: " + "9" * 5000 + "\n")
    with pytest.raises(ScenarioError, match="number too long"):
        load_sweep(path)
    path.write_text("levels: [2]\nagents: [random]\nseeds: 1\nbase_seed: !!int ''\n")
    with pytest.raises(ScenarioError, match="is not a valid !!int"):
        load_sweep(path)
    with pytest.raises(ScenarioError, match="is a folder"):
        load_sweep(tmp_path)


STRICT_GRAPH_CASES = {
    "version_1_5": (lambda d: set_at(d, ["graph", "version"], 1.5), "format version 1.5"),
    "version_text": (lambda d: set_at(d, ["graph", "version"], "1"), "format version '1'"),
    "version_true": (lambda d: set_at(d, ["graph", "version"], True), "format version True"),
    "directed_no": (lambda d: set_at(d, ["directed"], "no"), "'directed' must be true"),
    "label_number": (lambda d: set_at(d, ["nodes", 0, "label"], 5), "'label' must be text"),
    "label_escape": (
        lambda d: set_at(d, ["nodes", 0, "label"], "\x1b[2Jgone"), "holds control characters"
    ),
}


@pytest.mark.parametrize("case", sorted(STRICT_GRAPH_CASES))
def test_a_graph_json_the_schema_used_to_accept_is_refused(tmp_path, capsys, case):
    mutate, message = STRICT_GRAPH_CASES[case]
    data = graph_json()
    mutate(data)
    path = tmp_path / "g.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    code, _, err = cli(["graph", "show", str(path)], capsys)
    assert code == 2 and message in err and "\x1b" not in err


def test_a_graphml_file_with_two_graphs_is_refused(tmp_path, capsys):
    from cogarch.graphio import dumps_graph

    one = dumps_graph(read_graph(KNOWLEDGE), ".graphml")
    head, _, rest = one.partition("<graph ")
    body, _, tail = rest.rpartition("</graph>")
    path = tmp_path / "two.graphml"
    path.write_text(f"{head}<graph {body}</graph><graph {body}</graph>{tail}", encoding="utf-8")
    code, _, err = cli(["graph", "show", str(path)], capsys)
    assert code == 2 and "holds 2" in err


def test_a_gexf_attribute_class_networkx_cannot_read_is_exit_2(tmp_path, capsys):
    # Found by python tests/fuzz.py --count 3000 --seed 11: networkx raised RuntimeError.
    from cogarch.graphio import dumps_graph

    text = dumps_graph(read_graph(KNOWLEDGE), ".gexf")
    assert 'class="node"' in text
    path = tmp_path / "g.gexf"
    path.write_text(text.replace('class="node"', 'class="bogus"', 1), encoding="utf-8")
    code, _, err = cli(["graph", "show", str(path)], capsys)
    assert code == 2 and "unknown attribute class" in err


@pytest.mark.parametrize("suffix", [".gexf"])  # GraphML is parsed from text: no decoding
def test_an_xml_declaration_with_an_unknown_encoding_is_exit_2(tmp_path, capsys, suffix):
    # Found by python tests/fuzz.py --count 3000 --seed 11: LookupError from the XML parser.
    from cogarch.graphio import dumps_graph

    text = dumps_graph(read_graph(KNOWLEDGE), suffix)
    path = tmp_path / f"g{suffix}"
    path.write_text(text.replace("utf-8", "ut0", 1).replace("UTF-8", "ut0", 1), encoding="utf-8")
    code, _, err = cli(["graph", "show", str(path)], capsys)
    assert code == 2 and str(path) in err
