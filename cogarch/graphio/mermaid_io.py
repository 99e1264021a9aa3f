"""``.mmd``: a Mermaid flowchart, for drawing in Markdown (write only).

Nodes get short ids (``n0``, ``n1``, ...) with their labels in quotes, so any name is safe;
a comment line maps each short id to the concept id. Shapes: primitive pain ``(["..."])``,
abstract pain ``[/"..."/]``, resource ``[("...")]``, goal ``["..."]``. Edges carry their kind and
weight as the label; the arrow style follows the kind.
"""

from __future__ import annotations

import networkx as nx

SHAPES = {
    "pain": ('(["', '"])'),
    "abstract": ('[/"', '"/]'),
    "resource": ('[("', '")]'),
    "goal": ('["', '"]'),
}
ARROWS = {
    "relieves": "==>", "restores": "-->", "consumes": "-.->", "requires": "-.-o", "about": "--o",
}
CLASSES = {
    "pain": "fill:#fadbd8,stroke:#c0392b",
    "abstract": "fill:#fdebd0,stroke:#d35400,stroke-dasharray:4",
    "resource": "fill:#d6eaf8,stroke:#2471a3",
    "goal": "fill:#d5f5e3,stroke:#1e8449",
}


def escape(text: object) -> str:
    """Text safe inside a quoted Mermaid label (entity codes for ``"`` and ``#``)."""
    return str(text).replace("#", "#35;").replace('"', "#quot;").replace("\n", " ")


def dumps(graph: nx.DiGraph) -> str:
    ids = {node: f"n{i}" for i, node in enumerate(graph.nodes)}
    lines = [
        (
            f"%% {escape(graph.graph.get('format', ''))} version "
            f"{escape(graph.graph.get('version', ''))}, scenario "
            f"{escape(graph.graph.get('scenario', '')) or '-'}"
        ),
        "flowchart BT",
    ]
    members: dict[str, list[str]] = {}
    for node, data in graph.nodes(data=True):
        prefix = str(node).partition(":")[0]
        left, right = SHAPES.get(prefix, SHAPES["goal"])
        lines.append(f"    %% {ids[node]} = {escape(node)}")
        lines.append(f"    {ids[node]}{left}{escape(data.get('label', node))}{right}")
        members.setdefault(prefix, []).append(ids[node])
    for u, v, data in graph.edges(data=True):
        kind = data.get("kind", "")
        arrow = ARROWS.get(kind, "-->")
        label = f"{kind} {float(data.get('weight', 0.0)):.2f}"
        lines.append(f'    {ids[u]} {arrow}|"{escape(label)}"| {ids[v]}')
    for prefix, style in CLASSES.items():
        if prefix in members:
            lines.append(f"    classDef {prefix} {style}")
            lines.append(f"    class {','.join(members[prefix])} {prefix}")
    return "\n".join(lines) + "\n"
