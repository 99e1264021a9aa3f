"""A laid-out concept graph as inline SVG markup, for the HTML pages.

Nodes and edges carry ids (``n3``, ``e7``) so the run page's script can show each one from the
step it was learned and set an edge's width and weight label as it changes; in a static picture
(``graph draw OUT.html``) everything is shown. All text is escaped.
"""

from __future__ import annotations

import networkx as nx

from cogarch.report.hierarchy import Layout, kind_of, label_of
from cogarch.report.html import esc

X_UNIT = 150.0
Y_UNIT = 64.0
MARGIN = 24.0
RADIUS = 8.0

NODE_COLOR = {
    "pain": "#d62728",
    "abstract": "#9467bd",
    "resource": "#1f77b4",
    "goal": "#2ca02c",
    "more": "#999999",
}
EDGE_COLOR = {
    "relieves": "#d62728",
    "restores": "#2ca02c",
    "consumes": "#1f77b4",
    "about": "#9467bd",
}
LEGEND = (
    ("pain", "primitive pain"),
    ("abstract", "abstract pain"),
    ("resource", "resource"),
    ("goal", "goal (motor@sensor)"),
)


def edge_width(weight: float) -> float:
    return round(0.6 + 3.0 * max(0.0, min(1.0, weight)), 2)


def _xy(lay: Layout, node: str) -> tuple[float, float]:
    x, y = lay.pos[node]
    return MARGIN + x * X_UNIT, MARGIN + y * Y_UNIT


def graph_svg(
    graph: nx.DiGraph, lay: Layout, *, svg_id: str = "graph"
) -> tuple[str, list[str], list[tuple[str, str]]]:
    """The ``<svg>`` markup, the drawn node ids in ``n{i}`` order and the edges in ``e{j}``
    order (so a script can address them)."""
    width = MARGIN * 2 + lay.width * X_UNIT
    height = MARGIN * 2 + lay.height * Y_UNIT + 8
    nodes = list(lay.pos)
    parts = [
        f'<svg id="{esc(svg_id)}" xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" '
        f'height="{height:.0f}" viewBox="0 0 {width:.0f} {height:.0f}" role="img">',
        "<defs>" + "".join(
            f'<marker id="arrow-{k}" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="6" '
            f'markerHeight="6" orient="auto-start-reverse"><path d="M0,0L10,5L0,10z" '
            f'fill="{c}"/></marker>'
            for k, c in EDGE_COLOR.items()
        ) + "</defs>",
    ]
    for j, (u, v) in enumerate(lay.edges):
        data = graph.edges[u, v]
        kind = str(data.get("kind", "relieves"))
        (x1, y1), (x2, y2) = _xy(lay, u), _xy(lay, v)
        dx, dy = x2 - x1, y2 - y1
        dist = max((dx * dx + dy * dy) ** 0.5, 1e-9)
        sx, sy = dx / dist * (RADIUS + 2), dy / dist * (RADIUS + 2)
        weight = float(data.get("weight", 0.0))
        dash = ' stroke-dasharray="4 3"' if kind == "about" else ""
        parts.append(
            f'<g class="e" id="e{j}"><line x1="{x1 + sx:.1f}" y1="{y1 + sy:.1f}" '
            f'x2="{x2 - sx:.1f}" y2="{y2 - sy:.1f}" stroke="{EDGE_COLOR.get(kind, "#555")}" '
            f'stroke-width="{edge_width(weight)}"{dash} marker-end="url(#arrow-{esc(kind)})">'
            f"<title>{esc(label_of(graph, u, lay))} {esc(kind)} {esc(label_of(graph, v, lay))}"
            f"</title></line>"
            + (
                ""
                if kind == "about"
                else f'<text class="w" x="{(x1 + x2) / 2 + 4:.1f}" y="{(y1 + y2) / 2:.1f}" '
                f'font-size="9" fill="#666">{weight:.2f}</text>'
            )
            + "</g>"
        )
    for i, n in enumerate(nodes):
        x, y = _xy(lay, n)
        kind = kind_of(graph, n)
        parts.append(
            f'<g class="n" id="n{i}"><circle cx="{x:.1f}" cy="{y:.1f}" r="{RADIUS}" '
            f'fill="{NODE_COLOR.get(kind, "#555")}"><title>{esc(n)}</title></circle>'
            f'<text x="{x:.1f}" y="{y - RADIUS - 4:.1f}" font-size="11" text-anchor="middle">'
            f"{esc(label_of(graph, n, lay))}</text></g>"
        )
    parts.append("</svg>")
    return "".join(parts), nodes, list(lay.edges)


def legend_html() -> str:
    """The colours of node and edge kinds, as a line of text."""
    dot = "".join(
        f'<span style="color:{NODE_COLOR[k]}">&#9679;</span> {esc(text)} &nbsp; '
        for k, text in LEGEND
    )
    line = "".join(
        f'<span style="color:{c}">&#9472;&#9472;</span> {esc(k)} &nbsp; '
        for k, c in EDGE_COLOR.items()
    )
    return f'<p class="note">{dot}<br>{line} (edge width and label: weight)</p>'
