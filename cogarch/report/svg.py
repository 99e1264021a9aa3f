"""A laid-out concept graph as SVG markup: ``graph draw OUT.svg``, the ``.html`` picture and the
run page's graph panel.

The geometry is :mod:`cogarch.report.geometry`'s (boxes, polylines, arrowheads, the legend), so
the SVG and matplotlib's PNG are the same picture. Nodes and edges carry ids (``n3``, ``e7``)
so the run page's script can show each one from the step it was learned and set an edge's width
and weight label as it changes; in a static picture everything is shown. All text is escaped.
"""

from __future__ import annotations

import networkx as nx

from cogarch.report.geometry import (
    EDGE_COLOR,
    FONT,
    LEGEND_FONT,
    NODE_COLOR,
    NODE_FILL,
    TITLE_FONT,
    WEIGHT_FONT,
    Line,
    Picture,
    Point,
    edge_width,
    picture,
)
from cogarch.report.hierarchy import Layout
from cogarch.report.html import esc

FONT_FAMILY = "DejaVu Sans, Verdana, Arial, sans-serif"


def _pts(points: list[Point] | tuple[Point, ...]) -> str:
    return " ".join(f"{x:.1f},{y:.1f}" for x, y in points)


def _edge(j: int, line: Line, names: tuple[str, str], ends: tuple[int, int]) -> str:
    color = EDGE_COLOR.get(line.kind, "#555555")
    dash = ' stroke-dasharray="5 3"' if line.kind == "about" else ""
    weight = (
        "" if line.weight_at is None else
        f'<text class="w" x="{line.weight_at[0]:.1f}" y="{line.weight_at[1]:.1f}" '
        f'font-size="{WEIGHT_FONT:g}" fill="#444" stroke="#fff" stroke-width="3" '
        f'paint-order="stroke">{line.weight:.2f}</text>'
    )
    return (
        f'<g class="e" id="e{j}" data-u="n{ends[0]}" data-v="n{ends[1]}">'
        f"<title>{esc(names[0])} {esc(line.kind)} {esc(names[1])}"
        f'</title><polyline points="{_pts(line.points)}" fill="none" stroke="{color}" '
        f'stroke-width="{edge_width(line.weight)}"{dash}/>'
        f'<polygon class="a" points="{_pts(line.arrow)}" fill="{color}"/>{weight}</g>'
    )


def _legend(pic: Picture) -> str:
    parts = ['<g class="legend">']
    for item in pic.legend:
        if item.kind == "node":
            parts.append(
                f'<rect x="{item.x:.1f}" y="{item.y - 6:.1f}" width="16" height="12" rx="3" '
                f'fill="{NODE_FILL[item.key]}" stroke="{NODE_COLOR[item.key]}"/>')
        elif item.kind == "edge":
            color = EDGE_COLOR[item.key]
            dash = ' stroke-dasharray="5 3"' if item.key == "about" else ""
            x0, x1 = item.x, item.x + 26
            parts.append(
                f'<line x1="{x0:.1f}" y1="{item.y:.1f}" x2="{x1 - 7:.1f}" y2="{item.y:.1f}" '
                f'stroke="{color}" stroke-width="2"{dash}/><polygon points="'
                f'{_pts(((x1, item.y), (x1 - 8, item.y - 4), (x1 - 8, item.y + 4)))}" '
                f'fill="{color}"/>')
        parts.append(
            f'<text x="{item.text_x:.1f}" y="{item.y + LEGEND_FONT * 0.35:.1f}" '
            f'font-size="{LEGEND_FONT:g}" fill="#444">{esc(item.text)}</text>')
    parts.append("</g>")
    return "".join(parts)


def picture_svg(graph: nx.DiGraph, pic: Picture, *, svg_id: str = "graph") -> str:
    """The ``<svg>`` element of ``pic`` (no XML declaration)."""
    w, h = f"{pic.width:.0f}", f"{pic.height:.0f}"
    parts = [
        f'<svg id="{esc(svg_id)}" xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
        f'viewBox="0 0 {w} {h}" role="img" font-family="{FONT_FAMILY}">',
        f'<rect class="bg" x="0" y="0" width="{w}" height="{h}" fill="#ffffff"/>',
    ]
    if pic.title:
        parts.append(f'<text class="title" x="14" y="{pic.title_y:.1f}" '
                     f'font-size="{TITLE_FONT:g}" font-weight="bold">{esc(pic.title)}</text>')
    parts.append(_legend(pic))
    names = {b.node: b.full for b in pic.boxes}
    index = {b.node: i for i, b in enumerate(pic.boxes)}
    parts += [_edge(j, line, (names[line.edge[0]], names[line.edge[1]]),
                    (index[line.edge[0]], index[line.edge[1]]))
              for j, line in enumerate(pic.lines)]
    for i, b in enumerate(pic.boxes):
        parts.append(
            f'<g class="n" id="n{i}" data-label="{esc(b.full)}"><title>{esc(b.node)}</title>'
            f'<rect x="{b.x:.1f}" y="{b.y:.1f}" width="{b.w:.1f}" height="{b.h:.1f}" rx="5" '
            f'fill="{NODE_FILL.get(b.kind, "#eeeeee")}" '
            f'stroke="{NODE_COLOR.get(b.kind, "#555")}" stroke-width="1.5"/>'
            f'<text x="{b.x + b.w / 2:.1f}" y="{b.y + b.h / 2 + FONT * 0.35:.1f}" '
            f'font-size="{FONT:g}" text-anchor="middle" fill="#222">{esc(b.label)}</text></g>'
        )
    parts.append("</svg>")
    return "".join(parts)


def graph_svg(
    graph: nx.DiGraph, lay: Layout, *, svg_id: str = "graph", title: str | None = None
) -> tuple[str, list[str], list[tuple[str, str]]]:
    """The ``<svg>`` markup, the drawn node ids in ``n{i}`` order and the edges in ``e{j}``
    order (so a script can address them)."""
    pic = picture(graph, lay, title=title)
    return picture_svg(graph, pic, svg_id=svg_id), [b.node for b in pic.boxes], list(lay.edges)
