"""A laid-out concept graph in pixels: each node's box, each edge's polyline and arrowhead, the
legend; what :mod:`cogarch.report.svg` writes as SVG and :mod:`cogarch.report.draw` paints with
matplotlib, so the two pictures are the same.

Why no edge passes through a box: every box of a row lies in the row's band (its centre line
plus or minus half a box); an edge between two adjacent rows runs from the bottom of the upper
box to the top of the lower one, so it stays in the empty strip between the bands; where it
crosses a row it does so down its own waypoint slot, which no box occupies (boxes are narrower
than a slot); an edge within one row joins neighbours side to side (a resource and its abstract
pain) or dips into the strip below the row; an edge from one column's last row to the next
column's first runs through the strip below the one, the gap between the columns and the strip
above the other. ``tests/test_graph_picture.py`` checks this on the drawn coordinates.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from collections.abc import Iterator
from dataclasses import dataclass

import networkx as nx

from cogarch.report.hierarchy import COLUMN_GAP, Layout, kind_of, label_of

#: Font sizes (px) of node labels, weights, the legend and the title.
FONT, WEIGHT_FONT, LEGEND_FONT, TITLE_FONT = 11.0, 9.0, 11.0, 13.0
#: A box's height, the padding either side of its label, the empty space between two slots.
BOX_H, BOX_PAD, SLOT_GAP = 22.0, 7.0, 26.0
#: Height of a row: its band (a box) and the strip below it where edges run.
ROW_H = 70.0
#: Labels longer than this many characters are cut with an ellipsis (the full name is the
#: box's tooltip).
MAX_LABEL = 28
MARGIN = 14.0
#: Arrowhead length and half width; how far a lane runs from the boxes it joins.
ARROW_LEN, ARROW_HALF = 9.0, 4.5
LANE = (ROW_H - BOX_H) / 2
#: The narrowest picture (so the legend has room).
MIN_WIDTH = 420.0

NODE_COLOR = {
    "pain": "#d62728",
    "abstract": "#9467bd",
    "resource": "#1f77b4",
    "goal": "#2ca02c",
    "more": "#999999",
}
NODE_FILL = {
    "pain": "#f9d4d4",
    "abstract": "#e9e1f2",
    "resource": "#d2e4f1",
    "goal": "#d5ecd5",
    "more": "#eeeeee",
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
EDGE_LEGEND = (
    ("relieves", "goal relieves pain"),
    ("restores", "goal restores resource"),
    ("consumes", "goal consumes resource"),
    ("about", "abstract pain is about"),
)
WEIGHT_NOTE = "line width and number: the edge's weight"

Point = tuple[float, float]

# Average advance of DejaVu Sans glyphs, in em (about; a label's box is sized from these).
_NARROW = set("ijlI.,:;'!|()[]{} ")
_SMALL = set("frt-")
_WIDE = set("mwMW@%&")


def text_width(text: str, size: float) -> float:
    """About how wide ``text`` is at ``size`` px in a sans-serif font (a little generous)."""
    em = 0.0
    for ch in text:
        if ch in _NARROW:
            em += 0.34
        elif ch in _SMALL:
            em += 0.44
        elif ch in _WIDE:
            em += 0.95
        elif ch.isupper() or ch.isdigit():
            em += 0.70
        else:
            em += 0.62
    return em * size


def clip(label: str) -> str:
    return label if len(label) <= MAX_LABEL else label[:MAX_LABEL - 1] + "\u2026"


def edge_width(weight: float) -> float:
    return round(0.6 + 3.0 * max(0.0, min(1.0, weight)), 2)


@dataclass(frozen=True)
class Box:
    node: str
    kind: str
    label: str  # as shown (clipped)
    full: str  # the whole label
    x: float  # left
    y: float  # top
    w: float
    h: float


@dataclass(frozen=True)
class Line:
    edge: tuple[str, str]
    kind: str
    weight: float
    points: list[Point]  # from u to the arrowhead's base
    arrow: tuple[Point, Point, Point]  # tip, then the base's corners
    weight_at: Point | None  # where the weight is written (None: an about edge)


@dataclass(frozen=True)
class LegendItem:
    kind: str  # "node", "edge" or "note"
    key: str
    text: str
    x: float  # the swatch's left
    y: float  # the line's centre
    text_x: float


@dataclass(frozen=True)
class Picture:
    width: float
    height: float
    title: str | None
    boxes: list[Box]  # in the layout's node order
    lines: list[Line]  # in the layout's edge order
    legend: list[LegendItem]
    title_y: float


def picture(graph: nx.DiGraph, lay: Layout, *, title: str | None = None) -> Picture:
    """Boxes, lines and legend of ``lay`` in pixels (a title line on top if given)."""
    labels = {n: label_of(graph, n, lay) for n in lay.pos}
    box_w = {n: text_width(clip(t), FONT) + 2 * BOX_PAD for n, t in labels.items()}
    slot = max([*box_w.values(), 60.0]) + SLOT_GAP
    draw_w = max(MIN_WIDTH, 2 * MARGIN + lay.width * slot)
    title_y = MARGIN + TITLE_FONT * 0.8
    top = MARGIN + (TITLE_FONT + 10 if title else 0)
    legend, legend_h = _legend(graph, lay, top, draw_w)
    top += legend_h + 4
    frame = _Frame(lay=lay, slot=slot, left=MARGIN + (draw_w - 2 * MARGIN - lay.width * slot) / 2,
                   top=top)
    boxes = []
    for n, (x, y) in lay.pos.items():
        cx, cy = frame.left + x * slot, top + y * ROW_H
        boxes.append(Box(n, kind_of(graph, n), clip(labels[n]), labels[n], cx - box_w[n] / 2,
                         cy - BOX_H / 2, box_w[n], BOX_H))
    plans = _edge_points(frame, {b.node: b for b in boxes})
    lines = []
    for e in lay.edges:
        upper = e[0] if lay.level[e[0]] <= lay.level[e[1]] else e[1]
        lines.append(_line(graph, e, plans[e] if upper == e[0] else plans[e][::-1]))
    height = top + lay.height * ROW_H + MARGIN
    return Picture(draw_w, height, title, boxes, lines, legend, title_y)


@dataclass(frozen=True)
class _Frame:
    """Where a layout lands in pixels: a slot's width, the drawing's left and its first row's
    top."""

    lay: Layout
    slot: float
    left: float
    top: float

    def at(self, x: float, row: int) -> Point:
        """The pixel centre of slot ``x`` in hierarchy row ``row``."""
        _, y = self.lay.place(row)
        return self.left + x * self.slot, self.top + y * ROW_H

    def gap_x(self, column: int) -> float:
        """The x of the lane in the gap right of ``column``."""
        cx, cw = self.lay.columns[column]
        return self.left + (cx + cw + COLUMN_GAP / 2) * self.slot


#: The edge ends that meet one side of one box, by (node, side): where the edge comes from (x),
#: the edge, the index of its end point and of the lane leg that must move with it (or None).
_Ends = dict[tuple[str, str], list[tuple[float, tuple[str, str], int, int | None]]]


def _edge_points(frame: _Frame, box_of: dict[str, Box]) -> dict[tuple[str, str], list[Point]]:
    """Each drawn edge's points from its upper end to its lower end, the ends that meet one
    side of one box spread apart."""
    lay = frame.lay
    plans: dict[tuple[str, str], list[Point]] = {}
    ends: _Ends = defaultdict(list)
    hops = itertools.count()  # wrapped edges, so that their lanes in a gap differ
    for e in lay.edges:
        route = lay.routes[e]
        upper, lower = e if lay.level[e[0]] <= lay.level[e[1]] else (e[1], e[0])
        if len(route) == 2 and route[0][1] == route[1][1]:
            plans[e] = _within_row(e, route, (upper, lower), frame=frame, box_of=box_of,
                                   ends=ends)
        else:
            plans[e] = _across_rows(e, route, (upper, lower), frame=frame, ends=ends, hops=hops)
    _spread(ends, plans, box_of)
    return plans


def _within_row(
    e: tuple[str, str],
    route: list[tuple[float, int]],
    upper_lower: tuple[str, str],
    *,
    frame: _Frame,
    box_of: dict[str, Box],
    ends: _Ends,
) -> list[Point]:
    """An edge within one row: neighbours side to side, others by a lane in the strip below."""
    upper, lower = upper_lower
    (xa, r), (xb, _) = route
    (ax, ay), (bx, _) = frame.at(xa, r), frame.at(xb, r)
    if abs(xa - xb) <= 1.0 + 1e-9:  # neighbours: side to side
        sa = box_of[upper].w / 2 if bx > ax else -box_of[upper].w / 2
        sb = box_of[lower].w / 2 if ax > bx else -box_of[lower].w / 2
        return [(ax + sa, ay), (bx + sb, ay)]
    y = ay + BOX_H / 2  # a lane in the strip below the row
    ends[(upper, "bottom")].append((bx, e, 0, 1))
    ends[(lower, "bottom")].append((ax, e, 3, 2))
    return [(ax, y), (ax, y + LANE), (bx, y + LANE), (bx, y)]


def _across_rows(
    e: tuple[str, str],
    route: list[tuple[float, int]],
    upper_lower: tuple[str, str],
    *,
    frame: _Frame,
    ends: _Ends,
    hops: Iterator[int],
) -> list[Point]:
    """An edge down the rows: bottom of the upper box, down each waypoint's slot, top of the
    lower box; at a wrap, round both columns through the gap between them."""
    lay = frame.lay
    pts: list[Point] = []
    first_leg: int | None = None
    last_leg: int | None = None
    for i, (x, r) in enumerate(route):
        px, py = frame.at(x, r)
        if i == 0:
            pts.append((px, py + BOX_H / 2))
            continue
        prev_col = lay.place(route[i - 1][1])[0]
        if lay.place(r)[0] != prev_col:  # a wrap: round both columns
            lx, ly = pts[-1]
            g = frame.gap_x(prev_col) + 6.0 * ((next(hops) % 5) - 2)
            up_y = frame.top + LANE / 2
            if i == 1:
                first_leg = 1
            pts += [(lx, ly + LANE), (g, ly + LANE), (g, up_y), (px, up_y)]
            if i == len(route) - 1:
                last_leg = len(pts) - 1
        if i == len(route) - 1:
            pts.append((px, py - BOX_H / 2))
        else:  # down the waypoint's own slot
            pts += [(px, py - BOX_H / 2), (px, py + BOX_H / 2)]
    upper, lower = upper_lower
    ends[(upper, "bottom")].append((pts[1][0], e, 0, first_leg))
    ends[(lower, "top")].append((pts[-2][0], e, len(pts) - 1, last_leg))
    return pts


def _spread(
    ends: _Ends, plans: dict[tuple[str, str], list[Point]], box_of: dict[str, Box]
) -> None:
    """Spread the ends that meet one side of one box, in the order of where they come from."""
    for (n, _side), items in ends.items():
        k = len(items)
        if k < 2:
            continue
        step = min(12.0, (box_of[n].w - 12.0) / (k - 1))
        for i, (_, e, idx, leg) in enumerate(sorted(items, key=lambda t: (t[0], t[1]))):
            dx = (i - (k - 1) / 2) * step
            pts = plans[e]
            for j in (idx,) if leg is None else (idx, leg):
                pts[j] = (pts[j][0] + dx, pts[j][1])


def _line(graph: nx.DiGraph, e: tuple[str, str], pts: list[Point]) -> Line:
    data = graph.edges[e]
    kind = str(data.get("kind", "relieves"))
    (x1, y1), (x2, y2) = pts[-2], pts[-1]
    dx, dy = x2 - x1, y2 - y1
    dist = max((dx * dx + dy * dy) ** 0.5, 1e-9)
    ux, uy = dx / dist, dy / dist
    length = min(ARROW_LEN, dist * 0.8)
    bx, by = x2 - ux * length, y2 - uy * length
    arrow = ((x2, y2), (bx - uy * ARROW_HALF, by + ux * ARROW_HALF),
             (bx + uy * ARROW_HALF, by - ux * ARROW_HALF))
    body = [*pts[:-1], (bx, by)]
    weight_at = None
    if kind != "about":  # on the longest stretch that is not a waypoint's pass through a row
        segs = [(a, b) for a, b in zip(body, body[1:], strict=False)
                if not (abs(a[0] - b[0]) < 1e-9 and abs(abs(a[1] - b[1]) - BOX_H) < 1e-6)]
        (ax, ay), (bx2, by2) = max(
            segs or list(zip(body, body[1:], strict=False)),
            key=lambda s: (s[0][0] - s[1][0]) ** 2 + (s[0][1] - s[1][1]) ** 2)
        weight_at = ((ax + bx2) / 2 + 4.0, (ay + by2) / 2 + 3.0)
    return Line(e, kind, float(data.get("weight", 0.0)), body, arrow, weight_at)


def _legend(graph: nx.DiGraph, lay: Layout, top: float,
            width: float) -> tuple[list[LegendItem], float]:
    """The legend's items flowed into lines of the picture's width; its height."""
    kinds = {kind_of(graph, n) for n in lay.pos}
    entries: list[tuple[str, str, str]] = [("node", k, t) for k, t in LEGEND]
    if "more" in kinds:
        entries.append(("node", "more", "nodes not drawn"))
    entries += [("edge", k, t) for k, t in EDGE_LEGEND]
    entries.append(("note", "", WEIGHT_NOTE))
    line_h = LEGEND_FONT + 8
    items: list[LegendItem] = []
    x, y = MARGIN, top + line_h / 2
    for kind, key, text in entries:
        swatch = {"node": 16.0, "edge": 26.0, "note": 0.0}[kind]
        need = swatch + (6.0 if swatch else 0.0) + text_width(text, LEGEND_FONT) + 16.0
        if x > MARGIN and x + need > width - MARGIN:
            x, y = MARGIN, y + line_h
        items.append(LegendItem(kind, key, text, x, y, x + swatch + (6.0 if swatch else 0.0)))
        x += need
    return items, y + line_h / 2 - top
