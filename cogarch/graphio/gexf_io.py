"""``.gexf``: GEXF 1.2 via networkx (for Gephi), attributes flattened to scalars.

GEXF has no graph attributes, so ``format``, ``version``, ``scenario`` and the rest are kept as
a JSON object in ``<meta><description>``. The modification date is left out so that the same
graph always gives the same file.
"""

from __future__ import annotations

import io
import json
from xml.etree.ElementTree import Element, ParseError, SubElement, fromstring, tostring

import networkx as nx
from networkx.readwrite.gexf import GEXFWriter

from cogarch.errors import GraphFileError
from cogarch.files.strictjson import loads_json
from cogarch.graphio.schema import flat_copy

_NS = "{http://www.gexf.net/1.2draft}"


def dumps(graph: nx.DiGraph) -> str:
    flat = flat_copy(graph)
    writer = GEXFWriter(encoding="utf-8", prettyprint=True)
    writer.add_graph(flat)
    meta: Element = writer.xml.find("meta")
    meta.attrib.pop("lastmodifieddate", None)
    meta.find("creator").text = "cogarch"  # type: ignore[union-attr]
    SubElement(meta, "description").text = json.dumps(flat.graph, sort_keys=True)
    writer.indent(writer.xml)
    return "<?xml version='1.0' encoding='utf-8'?>\n" + tostring(writer.xml).decode("utf-8")


def loads(text: str, *, source: str) -> nx.DiGraph:
    data = text.encode("utf-8")
    try:
        root = fromstring(data)
    except ParseError as exc:
        line, col = exc.position
        raise GraphFileError(f"{source}:{line}:{col}: not valid XML: {exc}") from None
    except LookupError as exc:  # an XML declaration naming an unknown encoding
        raise GraphFileError(f"{source}: not valid XML: {exc}") from None
    if root.tag.rpartition("}")[2] != "gexf":
        raise GraphFileError(f"{source}: not a GEXF file (root element <{root.tag}>)")
    try:
        graph = nx.read_gexf(io.BytesIO(data))
    except (nx.NetworkXError, KeyError, ValueError, TypeError, AttributeError) as exc:
        raise GraphFileError(f"{source}: not a readable GEXF graph: {exc}") from None
    except RuntimeError:  # networkx's reader re-raises nothing on an unknown attribute class
        raise GraphFileError(
            f"{source}: not a readable GEXF graph (an unknown attribute class)"
        ) from None
    if not isinstance(graph, nx.DiGraph) or graph.is_multigraph():
        raise GraphFileError(f"{source}: GEXF graph must be directed, without parallel edges")
    graph.graph.clear()  # networkx's mode/defaults; the graph's own attributes follow
    description = root.find(f"{_NS}meta/{_NS}description")
    if description is None:
        description = root.find("meta/description")
    if description is not None and description.text:
        # strict and bounded (nesting, numbers, duplicate keys): json.loads would recurse
        attrs = loads_json(
            description.text, source=f"{source}: <meta><description>", error=GraphFileError
        )
        if not isinstance(attrs, dict):
            raise GraphFileError(
                f"{source}: <meta><description> must hold the graph attributes as a JSON object"
            )
        graph.graph.update(attrs)
    return graph
