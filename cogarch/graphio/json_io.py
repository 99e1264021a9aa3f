"""``.json``: networkx node-link data, the canonical format (every attribute, exact types).

The graph attributes (``format``, ``version``, ``scenario``, ...) sit under ``"graph"``; nodes
under ``"nodes"`` (``id`` plus attributes), edges under ``"edges"`` (``source``, ``target`` plus
attributes).
"""

from __future__ import annotations

import json

import networkx as nx

from cogarch.errors import GraphFileError
from cogarch.files.strictjson import loads_json
from cogarch.text import shown


def dumps(graph: nx.DiGraph) -> str:
    data = nx.node_link_data(graph, edges="edges")
    return json.dumps(data, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def loads(text: str, *, source: str) -> nx.DiGraph:
    data = loads_json(text, source=source, error=GraphFileError)
    if not isinstance(data, dict):
        raise GraphFileError(f"{source}: expected a JSON object (networkx node-link data)")
    for key, kind in (("graph", dict), ("nodes", list), ("edges", list)):
        if key not in data:
            raise GraphFileError(f"{source}: missing field {key!r} (networkx node-link data)")
        if not isinstance(data[key], kind):
            raise GraphFileError(f"{source}: field {key!r} must be a JSON {kind.__name__}")
    for i, node in enumerate(data["nodes"]):
        if not isinstance(node, dict) or not isinstance(node.get("id"), str):
            raise GraphFileError(f"{source}: nodes[{i}]: missing field 'id' (text)")
    known = {n["id"] for n in data["nodes"]}
    for i, edge in enumerate(data["edges"]):
        if not isinstance(edge, dict) or "source" not in edge or "target" not in edge:
            raise GraphFileError(f"{source}: edges[{i}]: missing field 'source' or 'target'")
        for end in ("source", "target"):
            if not isinstance(edge[end], str) or edge[end] not in known:
                raise GraphFileError(
                    f"{source}: edges[{i}]: {end} {shown(edge[end])} is not a node of the graph"
                )
    if data.get("multigraph"):
        raise GraphFileError(f"{source}: a multigraph is not a concept graph")
    if data.get("multigraph") not in (None, False):
        raise GraphFileError(f"{source}: field 'multigraph' must be false")
    if data.get("directed", True) is not True:
        raise GraphFileError(
            f"{source}: field 'directed' must be true (an undirected graph is not a concept graph)"
        )
    data = {**data, "directed": True, "multigraph": False}
    return nx.node_link_graph(data, edges="edges")
