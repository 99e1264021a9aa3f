"""The canonical .json format: node-link data, every attribute with its exact type."""

from __future__ import annotations

import json

import networkx as nx
import pytest
from graph_samples import learned_sample, paper6_truth

from cogarch.errors import GraphFileError
from cogarch.graphio import read_graph, write_graph
from cogarch.graphio.json_io import dumps, loads


@pytest.mark.parametrize("make", [paper6_truth, learned_sample])
def test_round_trip_keeps_nodes_edges_and_attributes(tmp_path, make):
    g = make()
    path = tmp_path / "g.json"
    write_graph(g, path)
    h = read_graph(path)
    assert nx.utils.graphs_equal(g, h)
    assert h.graph == g.graph
    for u, v, data in g.edges(data=True):
        assert h.edges[u, v] == data
        assert type(h.edges[u, v]["weight"]) is float


def test_file_is_networkx_node_link_with_format_and_version(tmp_path):
    path = tmp_path / "g.json"
    write_graph(learned_sample(), path)
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["graph"]["format"] == "cogarch-concepts"
    assert data["graph"]["version"] == 1
    assert {"id": "pain:hunger"}.items() <= data["nodes"][0].items()
    # networkx itself reads it (with the networkx 3.4+ key name).
    g = nx.node_link_graph(data, edges="edges")
    assert g.number_of_edges() == learned_sample().number_of_edges()


def test_output_is_deterministic():
    assert dumps(learned_sample()) == dumps(learned_sample())


def test_integer_weights_come_back_as_floats():
    g = paper6_truth()
    data = json.loads(dumps(g))
    for e in data["edges"]:
        e["weight"] = 1
    from cogarch.graphio import loads_graph

    h = loads_graph(json.dumps(data), ".json", source="g.json")
    assert all(type(d["weight"]) is float for _, _, d in h.edges(data=True))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{", "g.json:1:1: not valid JSON"),
        ("[1, 2]", "expected a JSON object"),
        ('{"graph": {}, "nodes": []}', "missing field 'edges'"),
        ('{"graph": {}, "nodes": {}, "edges": []}', "field 'nodes' must be a JSON list"),
        ('{"graph": {}, "nodes": [{"kind": "pain"}], "edges": []}', "nodes[0]: missing field 'id'"),
        (
            '{"graph": {}, "nodes": [], "edges": [{"source": "a", "target": "b"}]}',
            "edges[0]: source 'a' is not a node",
        ),
        ('{"directed": false, "graph": {}, "nodes": [], "edges": []}', "undirected"),
    ],
)
def test_malformed_json_names_the_problem(text, message):
    with pytest.raises(GraphFileError, match=None) as info:
        loads(text, source="g.json")
    assert message in str(info.value)
