"""The .dot format: parsed back by pydot (a real DOT parser), same nodes, edges and kinds."""

from __future__ import annotations

import pytest
from graph_samples import learned_sample, paper6_truth

from cogarch.errors import GraphFileError
from cogarch.graphio import read_graph, write_graph
from cogarch.graphio.dot_io import dumps, quote

pydot = pytest.importorskip("pydot")
# pydot uses pyparsing names that pyparsing 3.3 deprecates; not ours to fix.
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def _parse(text: str):
    graphs = pydot.graph_from_dot_data(text)
    assert graphs is not None and len(graphs) == 1, "pydot could not parse the DOT text"
    return graphs[0]


def _unquote(s: str) -> str:
    assert s.startswith('"') and s.endswith('"'), s
    return s[1:-1].replace('\\"', '"').replace("\\\\", "\\")


@pytest.mark.parametrize("make", [paper6_truth, learned_sample])
def test_dot_parses_with_the_same_nodes_edges_and_kinds(make):
    g = make()
    dot = _parse(dumps(g))
    assert dot.get_type() == "digraph"
    nodes = {
        _unquote(n.get_name()): n
        for n in dot.get_nodes()
        if n.get_name() not in ("node", "edge", "graph")
    }
    assert set(nodes) == set(g.nodes)
    for node, data in g.nodes(data=True):
        assert _unquote(nodes[node].get("label")) == data["label"]
        assert _unquote(nodes[node].get("kind")) == data["kind"]
    edges = {(_unquote(e.get_source()), _unquote(e.get_destination())): e for e in dot.get_edges()}
    assert set(edges) == set(g.edges)
    for u, v, data in g.edges(data=True):
        assert _unquote(edges[u, v].get("kind")) == data["kind"]
        assert float(_unquote(edges[u, v].get("w"))) == pytest.approx(data["weight"])


def test_awkward_names_are_quoted():
    g = paper6_truth()
    g.nodes["pain:hunger"]["label"] = 'say "hi" \\ now\nand then'
    dot = _parse(dumps(g))
    node = next(n for n in dot.get_nodes() if n.get_name() == '"pain:hunger"')
    assert node.get("label") == quote('say "hi" \\ now\nand then')


def test_dot_is_written_not_read(tmp_path):
    path = tmp_path / "g.dot"
    write_graph(paper6_truth(), path)
    with pytest.raises(GraphFileError, match="written, not read"):
        read_graph(path)
