"""The .gexf format: GEXF 1.2 via networkx, graph attributes kept in <meta><description>."""

from __future__ import annotations

import networkx as nx
import pytest
from graph_samples import learned_sample, paper6_truth

from cogarch.errors import GraphFileError
from cogarch.graphio import loads_graph, read_graph, write_graph
from cogarch.graphio.gexf_io import dumps


@pytest.mark.parametrize("make", [paper6_truth, learned_sample])
def test_round_trip_keeps_nodes_edges_and_attributes(tmp_path, make):
    g = make()
    path = tmp_path / "g.gexf"
    write_graph(g, path)
    h = read_graph(path)
    assert nx.utils.graphs_equal(g, h)
    assert h.graph == g.graph
    assert dict(h.nodes(data=True)) == dict(g.nodes(data=True))


def test_plain_networkx_reads_nodes_labels_and_weights(tmp_path):
    path = tmp_path / "g.gexf"
    write_graph(learned_sample(), path)
    g = nx.read_gexf(path)
    assert set(g.nodes) == set(learned_sample().nodes)
    assert g.nodes["abstract:food"]["label"] == "lack of food"
    assert g.edges["goal:Buy@Grocery", "resource:food"]["weight"] == 0.61


def test_output_is_deterministic_without_a_date():
    text = dumps(learned_sample())
    assert text == dumps(learned_sample())
    assert "lastmodifieddate" not in text


def test_mixed_int_and_float_weights_still_read_back():
    g = paper6_truth()
    g.edges["goal:Eat@Food", "pain:hunger"]["weight"] = 1  # an int, where the rest are floats
    g.edges["goal:Buy@Grocery", "resource:food"]["weight"] = 0.5
    h = loads_graph(dumps(g), ".gexf", source="g.gexf")
    assert h.edges["goal:Eat@Food", "pain:hunger"]["weight"] == 1.0
    assert h.edges["goal:Buy@Grocery", "resource:food"]["weight"] == 0.5


def test_a_gexf_file_from_elsewhere_has_no_format_attribute():
    text = "\n".join(nx.generate_gexf(nx.path_graph(3, create_using=nx.DiGraph)))
    with pytest.raises(GraphFileError, match="missing field 'format'"):
        loads_graph(text, ".gexf", source="g.gexf")


def test_other_xml_is_not_gexf():
    with pytest.raises(GraphFileError, match=r"not a GEXF file \(root element <graphml>\)"):
        loads_graph("<graphml/>", ".gexf", source="g.gexf")
