"""Schema checks on every graph read: format, version, node ids and kinds, edges, weights."""

from __future__ import annotations

import re
from pathlib import Path

import networkx as nx
import pytest
from graph_samples import learned_sample, paper6_truth

from cogarch.errors import GraphFileError, OutputError
from cogarch.graphio import FORMATS, graph_format, read_graph, write_graph
from cogarch.graphio.schema import MAX_PROBLEMS, flat_copy, validate
from tests.cli_helpers import cli


def _check(g: nx.DiGraph) -> str:
    with pytest.raises(GraphFileError) as info:
        validate(g, source="g.json")
    return str(info.value)


def test_a_valid_graph_is_returned_unchanged():
    g = learned_sample()
    h = validate(g, source="g.json")
    assert nx.utils.graphs_equal(g, h) and h.graph == g.graph


def test_missing_optional_fields_get_schema_defaults():
    g = nx.DiGraph(format="cogarch-concepts", version=1)
    g.add_node("goal:Eat@Food", kind="goal")
    g.add_node("pain:hunger", kind="pain")
    g.add_edge("goal:Eat@Food", "pain:hunger", kind="relieves", weight=0.5)
    h = validate(g, source="g.json")
    assert h.nodes["goal:Eat@Food"] == {
        "kind": "goal",
        "motor": "Eat",
        "sensor": "Food",
        "label": "Eat@Food",
        "created_at": -1,
    }
    assert h.edges["goal:Eat@Food", "pain:hunger"] == {
        "kind": "relieves",
        "weight": 0.5,
        "tries": 0,
        "successes": 0,
        "created_at": -1,
    }
    assert h.graph["scenario"] == ""


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda g: g.graph.pop("format"), "graph: missing field 'format'"),
        (lambda g: g.graph.update(format="x"), "format is 'x', expected 'cogarch-concepts'"),
        (lambda g: g.graph.pop("version"), "graph: missing field 'version'"),
        (lambda g: g.graph.update(version=2), "format version 2 is not supported"),
        (lambda g: g.nodes["pain:hunger"].pop("kind"), "node 'pain:hunger': missing field 'kind'"),
        (lambda g: g.nodes["pain:hunger"].update(kind="goal"), "kind is 'goal', but a pain:"),
        (lambda g: g.add_node("hunger", kind="pain"), "node 'hunger': id must be pain:NAME"),
        (lambda g: g.add_node("goal:Eat", kind="goal"), "a goal id is goal:MOTOR@SENSOR"),
        (
            lambda g: g.edges["goal:Eat@Food", "pain:hunger"].pop("weight"),
            "edge goal:Eat@Food -> pain:hunger: missing field 'weight'",
        ),
        (lambda g: g.edges["goal:Eat@Food", "pain:hunger"].pop("kind"), "missing field 'kind'"),
        (
            lambda g: g.edges["goal:Eat@Food", "pain:hunger"].update(kind="helps"),
            "kind 'helps' is not one of relieves, restores, consumes, requires, about",
        ),
        (
            lambda g: g.edges["goal:Eat@Food", "pain:hunger"].update(kind="restores"),
            "a 'restores' edge goes from goal: to resource: nodes",
        ),
        (
            lambda g: g.edges["goal:Eat@Food", "pain:hunger"].update(weight=1.5),
            "weight 1.5 is outside [0, 1]",
        ),
        (
            lambda g: g.edges["goal:Eat@Food", "pain:hunger"].update(weight="heavy"),
            "field 'weight' must be a number, got 'heavy'",
        ),
        (
            lambda g: g.edges["goal:Eat@Food", "pain:hunger"].update(tries=2.5),
            "field 'tries' must be an integer",
        ),
        (
            lambda g: g.nodes["abstract:food"].update(primitive=True),
            "field 'primitive' must be False",
        ),
    ],
)
def test_each_schema_violation_is_named(change, message):
    g = paper6_truth()
    change(g)
    text = _check(g)
    assert text.startswith("g.json: not a valid concept graph:")
    assert message in text


def test_long_lists_of_problems_are_cut():
    g = paper6_truth()
    for _, _, data in g.edges(data=True):
        data["weight"] = 7.0
    text = _check(g)
    assert text.count("outside [0, 1]") == MAX_PROBLEMS
    assert f"... and {g.number_of_edges() - MAX_PROBLEMS} more" in text


def test_flat_copy_types_schema_fields():
    g = paper6_truth()
    g.edges["goal:Eat@Food", "pain:hunger"].update(weight=1, tries=3.0)
    h = flat_copy(g)
    assert h.edges["goal:Eat@Food", "pain:hunger"]["weight"] == 1.0
    assert type(h.edges["goal:Eat@Food", "pain:hunger"]["tries"]) is int


@pytest.mark.parametrize("suffix", [s for s, f in FORMATS.items() if f.readable])
def test_not_utf8_is_refused(tmp_path, suffix):
    path = tmp_path / f"g{suffix}"
    write_graph(paper6_truth(), path)
    path.write_bytes(path.read_bytes().replace(b"hunger", b"hung\xe9r"))
    with pytest.raises(GraphFileError, match=r"not UTF-8 text \(byte 0xe9 at offset \d+\)"):
        read_graph(path)


def test_a_missing_file_and_an_unknown_suffix(tmp_path):
    with pytest.raises(GraphFileError, match="no such file"):
        read_graph(tmp_path / "nope.json")
    with pytest.raises(GraphFileError, match=r"unknown graph format '.txt' \(known: .json"):
        graph_format(tmp_path / "g.txt")


def test_a_graph_that_cannot_be_written_leaves_no_file(tmp_path):
    path = tmp_path / "g.json"
    g = learned_sample()
    g.graph["bad"] = float("nan")  # JSON has no NaN: the write must fail before the rename
    with pytest.raises(OutputError, match="out of range"):
        write_graph(g, path)
    assert list(tmp_path.iterdir()) == []


KNOWLEDGE = Path(__file__).resolve().parent.parent / "knowledge" / "paper-6.json"


def test_deeply_nested_json_in_a_gexf_description_is_an_error(tmp_path, capsys):
    """Issue 25's attack, finding F8: bounded nesting and integers in graph files."""
    gexf = tmp_path / "k.gexf"
    assert cli(["graph", "export", str(KNOWLEDGE), str(gexf)], capsys)[0] == 0
    text = gexf.read_text()
    start = text.index("<description>") + len("<description>")
    end = text.index("</description>")
    deep = '{"a": ' + "[" * 5000 + "]" * 5000 + "}"
    gexf.write_text(text[:start] + deep + text[end:])
    for args in (["graph", "show", str(gexf)], ["graph", "check", str(gexf), "paper-6"],
                 ["graph", "export", str(gexf), str(tmp_path / "o.json")],
                 ["run", "paper-6", "--steps", "10", "--quiet", "--load-graph", str(gexf)]):
        code, _, err = cli(args, capsys)
        assert code == 2 and "nested too deeply" in err, (args, err)
    assert not (tmp_path / "o.json").exists()


def test_a_400_digit_integer_in_graphml_is_an_error(tmp_path, capsys):
    """Issue 25's attack, finding F8: bounded nesting and integers in graph files."""
    graphml = tmp_path / "k.graphml"
    assert cli(["graph", "export", str(KNOWLEDGE), str(graphml)], capsys)[0] == 0
    text = graphml.read_text()
    key = re.search(r'<key id="(d\d+)" for="edge" attr.name="tries"', text)
    assert key is not None
    text, n = re.subn(f'<data key="{key[1]}">[0-9]+</data>',
                      f'<data key="{key[1]}">{"9" * 400}</data>', text, count=1)
    assert n == 1
    graphml.write_text(text)
    code, _, err = cli(["run", "paper-6", "--steps", "10", "--quiet", "--load-graph",
                        str(graphml)], capsys)
    assert code == 2 and "field 'tries'" in err and "Traceback" not in err, err


def test_a_float_in_an_integer_graph_field_is_refused_and_never_written(tmp_path, capsys):
    """Issue 25's attack, finding F10: writers write only what readers read."""
    from cogarch.errors import OutputError
    from cogarch.graphio import read_graph, write_graph

    bad = tmp_path / "bad.json"
    text, n = re.subn(r'"tries": [0-9]+', '"tries": 1e300', KNOWLEDGE.read_text(), count=1)
    assert n == 1  # the reference graph has a tries count to corrupt
    bad.write_text(text)
    code, _, err = cli(["graph", "export", str(bad), str(tmp_path / "out.graphml")], capsys)
    assert code == 2 and "field 'tries' must be an integer" in err, err
    assert not (tmp_path / "out.graphml").exists()
    graph = read_graph(KNOWLEDGE)
    u, v = next(iter(graph.edges))
    graph.edges[u, v]["tries"] = 10**300  # built in memory: the writer refuses it too
    for suffix in (".json", ".graphml", ".gexf"):
        with pytest.raises(OutputError, match="out of range"):
            write_graph(graph, tmp_path / f"w{suffix}")
    assert not list(tmp_path.glob("w.*"))
