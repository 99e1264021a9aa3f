"""The concept-graph schema: node ids, kinds and attributes shared by agents, export and checks."""

from cogarch.concepts.graph import (
    EDGE_KINDS,
    FORMAT_NAME,
    FORMAT_VERSION,
    NODE_KINDS,
    abstract_id,
    add_edge,
    add_node,
    edges_of_kind,
    goal_id,
    new_graph,
    pain_id,
    resource_id,
)

__all__ = [
    "EDGE_KINDS",
    "FORMAT_NAME",
    "FORMAT_VERSION",
    "NODE_KINDS",
    "abstract_id",
    "add_edge",
    "add_node",
    "edges_of_kind",
    "goal_id",
    "new_graph",
    "pain_id",
    "resource_id",
]
