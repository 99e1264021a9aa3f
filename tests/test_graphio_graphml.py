"""The .graphml format: networkx GraphML, attributes flattened to typed scalars."""

from __future__ import annotations

import networkx as nx
import pytest
from graph_samples import learned_sample, paper6_truth

from cogarch.errors import GraphFileError
from cogarch.graphio import loads_graph, read_graph, write_graph
from cogarch.graphio.graphml_io import dumps


@pytest.mark.parametrize("make", [paper6_truth, learned_sample])
def test_round_trip_keeps_nodes_edges_and_attributes(tmp_path, make):
    g = make()
    path = tmp_path / "g.graphml"
    write_graph(g, path)
    h = read_graph(path)
    assert nx.utils.graphs_equal(g, h)
    assert dict(h.nodes(data=True)) == dict(g.nodes(data=True))


def test_plain_networkx_reads_the_file(tmp_path):
    path = tmp_path / "g.graphml"
    write_graph(learned_sample(), path)
    g = nx.read_graphml(path)
    assert g.is_directed()
    assert g.graph["format"] == "cogarch-concepts"
    assert g.edges["goal:Eat@Food", "pain:hunger"]["weight"] == 0.9375
    assert g.nodes["abstract:food"]["primitive"] is False


def test_non_scalar_attributes_are_flattened_to_json_text():
    g = paper6_truth()
    g.nodes["pain:hunger"]["history"] = [0.1, 0.2]
    g.nodes["pain:hunger"]["unset"] = None
    h = loads_graph(dumps(g), ".graphml", source="g.graphml")
    assert h.nodes["pain:hunger"]["history"] == "[0.1, 0.2]"
    assert "unset" not in h.nodes["pain:hunger"]


def test_bad_xml_gives_the_position():
    with pytest.raises(GraphFileError, match=r"g.graphml:1:\d+: not valid XML"):
        loads_graph("<graphml><graph>", ".graphml", source="g.graphml")


def test_xml_that_is_not_graphml():
    with pytest.raises(GraphFileError, match="not a readable GraphML graph"):
        loads_graph("<svg/>", ".graphml", source="g.graphml")
