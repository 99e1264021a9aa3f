"""``.graphml``: GraphML via networkx, attributes flattened to scalars (typed keys)."""

from __future__ import annotations

from xml.etree.ElementTree import ParseError

import networkx as nx

from cogarch.errors import GraphFileError
from cogarch.graphio.schema import flat_copy


def dumps(graph: nx.DiGraph) -> str:
    return "\n".join(nx.generate_graphml(flat_copy(graph), prettyprint=True)) + "\n"


def loads(text: str, *, source: str) -> nx.DiGraph:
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
