"""``cogarch graph draw``: a picture of a concept graph laid out as its hierarchy.

``.svg`` and ``.png`` are drawn with matplotlib (the ``plot`` extra, also in ``report``): one
line collection for the edges and one scatter per node kind, so a capped 400-node picture draws
in about a second; ``.html`` is a page with the same layout as inline SVG (no plotly needed).
The layout and its caps are :mod:`cogarch.report.hierarchy`'s.
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx

from cogarch.errors import UsageError
from cogarch.files.atomic import atomic_path, write_text_atomic
from cogarch.report.hierarchy import MAX_NODES, Layout, kind_of, label_of, layout
from cogarch.report.html import esc, page
from cogarch.report.svg import EDGE_COLOR, LEGEND, NODE_COLOR, edge_width, graph_svg, legend_html

#: Output formats of ``graph draw``, by suffix.
DRAW_SUFFIXES = (".svg", ".png", ".html")
#: Inches per layout unit, and the largest figure side (inches) however large the layout.
X_INCH, Y_INCH, MAX_INCHES = 1.6, 0.55, 60.0
PNG_DPI = 80

_MATPLOTLIB_HINT = "graph draw .svg/.png needs matplotlib: pip install 'cogarch[report]'"


def title_of(graph: nx.DiGraph, source: str) -> str:
    scenario = graph.graph.get("scenario") or "unknown scenario"
    return (
        f"{source}: {scenario}, {graph.number_of_nodes():,} nodes, "
        f"{graph.number_of_edges():,} edges"
    )


def draw_graph(
    graph: nx.DiGraph, out: Path, *, source: str, max_nodes: int = MAX_NODES
) -> Layout:
    """Write the picture of ``graph`` to ``out`` (format from the suffix), atomically."""
    suffix = out.suffix.lower()
    if suffix not in DRAW_SUFFIXES:
        raise UsageError(
            f"{out}: unknown picture format {suffix or '(no suffix)'!r} "
            f"(known: {', '.join(DRAW_SUFFIXES)})"
        )
    lay = layout(graph, max_nodes=max_nodes)
    title = title_of(graph, source)
    if suffix == ".html":
        svg, _, _ = graph_svg(graph, lay)
        note = f'<p class="note">{esc(lay.note)}</p>' if lay.note else ""
        body = (
            f"<h1>{esc(title)}</h1>{legend_html()}{note}"
            f'<div style="overflow:auto">{svg}</div>'
        )
        write_text_atomic(out, page(title, body, scripts=[]))
        return lay
    _draw_matplotlib(graph, lay, out, title=title, suffix=suffix)
    return lay


def _draw_matplotlib(graph: nx.DiGraph, lay: Layout, out: Path, *, title: str,
                     suffix: str) -> None:
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.collections import LineCollection
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D
    except ImportError:
        raise UsageError(_MATPLOTLIB_HINT) from None
    width = min(MAX_INCHES, max(6.0, lay.width * X_INCH))
    height = min(MAX_INCHES, max(3.0, lay.height * Y_INCH + 1.2))
    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.01, 0.01, 0.98, 0.98 - 0.6 / height))
    ax.set_axis_off()
    ax.set_xlim(0, max(lay.width, 1.0))
    ax.set_ylim(lay.height, 0)  # level 0 at the top
    segments, colors, widths = [], [], []
    for u, v in lay.edges:
        data = graph.edges[u, v]
        segments.append([lay.pos[u], lay.pos[v]])
        colors.append(EDGE_COLOR.get(str(data.get("kind")), "#555555"))
        widths.append(edge_width(float(data.get("weight", 0.0))) * 0.8)
    ax.add_collection(LineCollection(segments, colors=colors, linewidths=widths, zorder=1))
    font = 7 if len(lay.pos) > 60 else 9
    for kind, color in NODE_COLOR.items():
        pts = [lay.pos[n] for n in lay.pos if kind_of(graph, n) == kind]
        if pts:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=40, c=color, zorder=2,
                       linewidths=0)
    for n, (x, y) in lay.pos.items():
        ax.text(x, y - 0.18, label_of(graph, n, lay), fontsize=font, ha="center", va="bottom",
                zorder=3)
    handles = [Line2D([], [], marker="o", linestyle="", color=NODE_COLOR[k], label=text)
               for k, text in LEGEND]
    handles += [Line2D([], [], color=c, label=k) for k, c in EDGE_COLOR.items()]
    fig.legend(handles=handles, loc="lower right", fontsize=7, ncols=2, frameon=False)
    heading = title if not lay.note else f"{title}\n{lay.note}"
    fig.text(0.01, 0.995, heading, fontsize=9, va="top", ha="left")
    fmt = suffix.lstrip(".")
    import matplotlib

    # a fixed salt: the SVG's element ids, like the rest of the file, depend only on the graph
    with matplotlib.rc_context({"svg.hashsalt": "cogarch"}), atomic_path(out, suffix=suffix) as tmp:
        fig.savefig(tmp, format=fmt, dpi=PNG_DPI, metadata=_metadata(fmt))


def _metadata(fmt: str) -> dict[str, str | None]:
    """No dates or versions in the file: the same graph gives the same picture."""
    if fmt == "svg":
        return {"Date": None, "Creator": None}
    return {"Software": None}
