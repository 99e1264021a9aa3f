"""``.graphml``: GraphML via networkx, attributes flattened to scalars (typed keys)."""

from __future__ import annotations

from xml.etree.ElementTree import ParseError, fromstring

import networkx as nx

from cogarch.errors import GraphFileError
from cogarch.graphio.schema import flat_copy


def dumps(graph: nx.DiGraph) -> str:
    return "\n".join(nx.generate_graphml(flat_copy(graph), prettyprint=True)) + "\n"


_GRAPH = "{http://graphml.graphdrawing.org/xmlns}graph"


def loads(text: str, *, source: str) -> nx.DiGraph:
    try:
        root = fromstring(text)
    except ParseError as exc:
        line, col = exc.position
        raise GraphFileError(f"{source}:{line}:{col}: not valid XML: {exc}") from None
    except LookupError as exc:  # an XML declaration naming an unknown encoding
        raise GraphFileError(f"{source}: not valid XML: {exc}") from None
    graphs = len(root.findall(_GRAPH)) + len(root.findall("graph"))
    if graphs > 1:
        raise GraphFileError(
            f"{source}: a concept graph file holds one graph, this one holds {graphs}"
        )
    try:
        graph = nx.parse_graphml(text, force_multigraph=False)
    except ParseError as exc:
        line, col = exc.position
        raise GraphFileError(f"{source}:{line}:{col}: not valid XML: {exc}") from None
    except (nx.NetworkXError, KeyError, ValueError, TypeError, AttributeError) as exc:
        raise GraphFileError(f"{source}: not a readable GraphML graph: {exc}") from None
    if not isinstance(graph, nx.DiGraph):
        raise GraphFileError(f"{source}: GraphML graph must be directed")
    for key in ("node_default", "edge_default"):  # networkx's bookkeeping, not graph data
        graph.graph.pop(key, None)
    return graph
