"""``cogarch graph draw``: a picture of a concept graph laid out as its hierarchy.

The layout is :mod:`cogarch.report.hierarchy`'s, the pixels :mod:`cogarch.report.geometry`'s
(boxes, polylines with arrowheads and weights, a legend). ``.svg`` is that geometry written as
SVG (:mod:`cogarch.report.svg`), ``.html`` a page holding the same SVG, ``.png`` the same
geometry painted with matplotlib (the ``plot`` extra, also in ``report``): one collection each
for the boxes, the lines and the arrowheads, so a capped 400-node picture paints in seconds.
The same graph gives the same bytes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import networkx as nx

from cogarch.errors import UsageError
from cogarch.files.atomic import atomic_path, write_text_atomic
from cogarch.report.geometry import (
    EDGE_COLOR,
    FONT,
    LEGEND_FONT,
    NODE_COLOR,
    NODE_FILL,
    TITLE_FONT,
    WEIGHT_FONT,
    Box,
    LegendItem,
    Line,
    Picture,
    edge_width,
    picture,
)
from cogarch.report.hierarchy import MAX_NODES, Layout, layout
from cogarch.report.html import esc, page
from cogarch.report.svg import graph_svg, picture_svg

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.patches import Polygon

#: Output formats of ``graph draw``, by suffix.
DRAW_SUFFIXES = (".svg", ".png", ".html")
#: Pixels per inch of the PNG (one picture pixel is one PNG pixel) and the largest side in
#: inches however large the layout (a larger picture is scaled down).
PNG_DPI, MAX_INCHES = 96, 60.0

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
        body = f'<h1>{esc(title)}</h1>{note}<div style="overflow:auto">{svg}</div>'
        write_text_atomic(out, page(title, body, scripts=[]))
        return lay
    heading = title if not lay.note else f"{title}; {lay.note}"
    pic = picture(graph, lay, title=heading)
    if suffix == ".svg":
        write_text_atomic(
            out, '<?xml version="1.0" encoding="UTF-8"?>\n' + picture_svg(graph, pic) + "\n")
        return lay
    _draw_png(pic, out)
    return lay


def _draw_png(pic: Picture, out: Path) -> None:
    """Paint ``pic`` with matplotlib: data units are the picture's pixels (y down)."""
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:
        raise UsageError(_MATPLOTLIB_HINT) from None
    scale = min(1.0, MAX_INCHES * PNG_DPI / max(pic.width, pic.height))
    fig = Figure(figsize=(pic.width / PNG_DPI * scale, pic.height / PNG_DPI * scale))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    ax.set_xlim(0, pic.width)
    ax.set_ylim(pic.height, 0)
    canvas = _Canvas(ax=ax, pt=72.0 / PNG_DPI * scale)
    _paint_lines(canvas, pic.lines)
    _paint_boxes(canvas, pic.boxes)
    _paint_legend(canvas, pic.legend)
    if pic.title:
        canvas.text(14, pic.title_y - TITLE_FONT * 0.35, pic.title, TITLE_FONT, ha="left",
                    fontweight="bold")
    with matplotlib.rc_context({"svg.hashsalt": "cogarch"}), atomic_path(out, suffix=".png") as tmp:
        fig.savefig(tmp, format="png", dpi=PNG_DPI, metadata={"Software": None})


@dataclass(frozen=True)
class _Canvas:
    """Matplotlib axes whose data units are the picture's pixels, and points per pixel."""

    ax: Axes
    pt: float

    def text(self, x: float, y: float, s: str, size: float, **kw: object) -> None:
        """Text centred vertically on ``y``, ``size`` in picture pixels, above everything."""
        self.ax.text(x, y, s, fontsize=size * self.pt, va="center", zorder=4,
                     **kw)  # type: ignore[arg-type]


def _paint_lines(canvas: _Canvas, lines: list[Line]) -> None:
    """The edges: polylines (an about edge dashed), arrowheads, and each weight on a halo."""
    from matplotlib import patheffects
    from matplotlib.collections import LineCollection, PolyCollection

    ax, pt = canvas.ax, canvas.pt
    ax.add_collection(LineCollection(
        [line.points for line in lines],
        colors=[EDGE_COLOR.get(line.kind, "#555555") for line in lines],
        linewidths=[edge_width(line.weight) * pt for line in lines],
        linestyles=[(0, (5, 3)) if line.kind == "about" else "solid" for line in lines],
        zorder=1))
    ax.add_collection(PolyCollection(
        [line.arrow for line in lines], closed=True, linewidths=0,
        facecolors=[EDGE_COLOR.get(line.kind, "#555555") for line in lines], zorder=2))
    for line in lines:
        if line.weight_at is not None:
            canvas.text(
                line.weight_at[0], line.weight_at[1] - WEIGHT_FONT * 0.35, f"{line.weight:.2f}",
                WEIGHT_FONT, color="#444444", ha="left",
                path_effects=[patheffects.withStroke(linewidth=3 * pt, foreground="white")])


def _paint_boxes(canvas: _Canvas, boxes: list[Box]) -> None:
    """The nodes: rounded boxes in their kind's colours, each with its label."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import FancyBboxPatch

    canvas.ax.add_collection(PatchCollection(
        [FancyBboxPatch((b.x, b.y), b.w, b.h, boxstyle="round,pad=0,rounding_size=5")
         for b in boxes],
        facecolors=[NODE_FILL.get(b.kind, "#eeeeee") for b in boxes],
        edgecolors=[NODE_COLOR.get(b.kind, "#555555") for b in boxes],
        linewidths=1.5 * canvas.pt, zorder=3))
    for b in boxes:
        canvas.text(b.x + b.w / 2, b.y + b.h / 2, b.label, FONT, ha="center", color="#222222")


def _paint_legend(canvas: _Canvas, legend: list[LegendItem]) -> None:
    """The legend: a swatch (a node's box or an edge's line and arrow) and text per item."""
    from matplotlib.patches import FancyBboxPatch

    ax, pt = canvas.ax, canvas.pt
    for item in legend:
        if item.kind == "node":
            ax.add_patch(FancyBboxPatch((item.x, item.y - 6), 16, 12,
                                        boxstyle="round,pad=0,rounding_size=3",
                                        facecolor=NODE_FILL[item.key],
                                        edgecolor=NODE_COLOR[item.key], linewidth=pt))
        elif item.kind == "edge":
            color = EDGE_COLOR[item.key]
            ax.plot([item.x, item.x + 19], [item.y, item.y], color=color, linewidth=2 * pt,
                    linestyle=(0, (5, 3)) if item.key == "about" else "solid")
            ax.add_patch(_triangle(item.x + 26, item.y, color))
        canvas.text(item.text_x, item.y, item.text, LEGEND_FONT, ha="left", color="#444444")


def _triangle(x: float, y: float, color: str) -> Polygon:
    from matplotlib.patches import Polygon

    return Polygon([(x, y), (x - 8, y - 4), (x - 8, y + 4)], closed=True, facecolor=color,
                   linewidth=0)
