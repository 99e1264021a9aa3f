"""Schema of a concept graph (a ``networkx.DiGraph``), version 1.

Nodes (id: attributes)
- ``pain:NAME``        kind="pain", primitive=True            a primitive pain of the scenario
- ``abstract:RES``     kind="pain", primitive=False,          the agent's own pain for lack of
                       resource="RES", bias=float             resource RES
                       ML agent also: importance=int (uses of RES that reduced a pain),
                       difficulty=int (failed attempts to get RES); bias is derived from them
- ``resource:NAME``    kind="resource"
- ``goal:MOTOR@SENSOR`` kind="goal", sensor, motor            a (sensor, motor) pair
Every node also has ``label`` (display text) and ``created_at`` (step, or -1 when given).

Edges (u -> v: kind), each with ``weight`` in [0, 1], ``tries`` and ``successes`` counts and
``created_at``
- goal -> pain:      "relieves"
- goal -> resource:  "restores" | "consumes" | "requires" (needed but kept: a tool, a place)
- abstract -> resource: "about"

The graph attribute ``format`` is "cogarch-concepts" and ``version`` is 1.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Literal

import networkx as nx


FORMAT_NAME = "cogarch-concepts"
FORMAT_VERSION = 1
NODE_KINDS = ("pain", "resource", "goal")
EDGE_KINDS = ("relieves", "restores", "consumes", "requires", "about")
EdgeKind = Literal["relieves", "restores", "consumes", "requires", "about"]


def pain_id(name: str) -> str:
    return f"pain:{name}"


def abstract_id(resource: str) -> str:
    return f"abstract:{resource}"


def resource_id(name: str) -> str:
    return f"resource:{name}"


def goal_id(motor: str, sensor: str) -> str:
    return f"goal:{motor}@{sensor}"


def new_graph(*, scenario: str = "") -> nx.DiGraph:
    """An empty concept graph with the format attributes set."""
    return nx.DiGraph(format=FORMAT_NAME, version=FORMAT_VERSION, scenario=scenario)


def add_node(graph: nx.DiGraph, node: str, *, created_at: int = -1, **attrs: object) -> bool:
    """Add ``node`` with attributes derived from its id; return True if it is new."""
    if node in graph:
        return False
    prefix, _, name = node.partition(":")
    if prefix == "pain":
        base: dict[str, object] = {"kind": "pain", "primitive": True, "label": name}
    elif prefix == "abstract":
        base = {"kind": "pain", "primitive": False, "resource": name, "label": f"lack of {name}",
                "bias": 0.0}
    elif prefix == "resource":
        base = {"kind": "resource", "label": name}
    elif prefix == "goal":
        motor, _, sensor = name.partition("@")
        base = {"kind": "goal", "motor": motor, "sensor": sensor, "label": name}
    else:
        raise ValueError(f"not a concept node id: {node!r}")
    base.update(attrs)
    graph.add_node(node, created_at=created_at, **base)
    return True


def add_edge(
    graph: nx.DiGraph, u: str, v: str, kind: EdgeKind, *, weight: float, created_at: int = -1
) -> bool:
    """Add edge ``u -kind-> v`` (nodes too); return True if it is new."""
    if graph.has_edge(u, v) and graph.edges[u, v]["kind"] == kind:
        return False
    add_node(graph, u, created_at=created_at)
    add_node(graph, v, created_at=created_at)
    graph.add_edge(u, v, kind=kind, weight=weight, tries=0, successes=0, created_at=created_at)
    return True


def edges_of_kind(graph: nx.DiGraph, kind: EdgeKind) -> Iterator[tuple[str, str, dict]]:
    for u, v, data in graph.edges(data=True):
        if data.get("kind") == kind:
            yield u, v, data
