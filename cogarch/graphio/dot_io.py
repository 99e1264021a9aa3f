"""``.dot``: Graphviz, for drawing (write only): every node and edge with label and kind.

Pains are ellipses (primitive: double), resources cylinders, goals boxes; edge styles follow
the kind. Schema fields ride along as quoted attributes (``kind``, ``w`` for the weight, since
Graphviz reads ``weight`` as an integer layout hint).
"""

from __future__ import annotations

import networkx as nx

NODE_STYLE = {
    "pain": 'shape=doublecircle, color="#c0392b"',
    "abstract": 'shape=ellipse, style=dashed, color="#d35400"',
    "resource": 'shape=cylinder, color="#2471a3"',
    "goal": 'shape=box, style=rounded, color="#1e8449"',
}
EDGE_STYLE = {
    "relieves": 'color="#c0392b", penwidth=2',
    "restores": 'color="#2471a3"',
    "consumes": 'color="#7f8c8d", style=dashed',
    "requires": 'color="#7f8c8d", style=dotted',
    "about": 'color="#d35400", style=dotted, arrowhead=odot',
}


def quote(text: object) -> str:
    """A DOT double-quoted string (only ``"`` and ``\\`` need escaping; newlines become \\n)."""
    s = str(text).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{s}"'


def dumps(graph: nx.DiGraph) -> str:
    name = f"cogarch concepts {graph.graph.get('scenario', '')}".strip()
    lines = [
        f"digraph {quote(name)} {{",
        (
            f"  graph [rankdir=BT, format={quote(graph.graph.get('format', ''))}, "
            f"version={quote(graph.graph.get('version', ''))}, "
            f"scenario={quote(graph.graph.get('scenario', ''))}];"
        ),
        '  node [fontname="Helvetica"];',
        '  edge [fontname="Helvetica", fontsize=10];',
    ]
    for node, data in graph.nodes(data=True):
        prefix = str(node).partition(":")[0]
        style = NODE_STYLE.get(prefix, "shape=box")
        lines.append(
            f"  {quote(node)} [label={quote(data.get('label', node))}, "
            f"kind={quote(data.get('kind', ''))}, {style}];"
        )
    for u, v, data in graph.edges(data=True):
        kind = data.get("kind", "")
        weight = float(data.get("weight", 0.0))
        lines.append(
            f"  {quote(u)} -> {quote(v)} [label={quote(f'{kind} {weight:.2f}')}, "
            f"kind={quote(kind)}, w={quote(f'{weight:.6g}')}, {EDGE_STYLE.get(kind, '')}];".replace(
                ", ];", "];"
            )
        )
    lines.append("}")
    return "\n".join(lines) + "\n"
