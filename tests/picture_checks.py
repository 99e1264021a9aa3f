"""Checks on a drawn concept graph's coordinates, shared by the picture tests and the browser
tests: no edge segment enters a node box other than its own two ends, every edge starts on its
source's box and its arrowhead's tip touches its target's box, no two boxes overlap."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

Rect = tuple[float, float, float, float]  # x, y, w, h
Point = tuple[float, float]
#: How far inside a box a line may go and still count as touching its edge (px).
TOUCH = 0.75


def enters(a: Point, b: Point, r: Rect, *, slack: float = TOUCH) -> bool:
    """Whether segment a-b passes through the inside of rectangle r shrunk by ``slack``
    (Liang-Barsky clipping)."""
    x0, y0, x1, y1 = r[0] + slack, r[1] + slack, r[0] + r[2] - slack, r[1] + r[3] - slack
    if x0 >= x1 or y0 >= y1:
        return False
    dx, dy = b[0] - a[0], b[1] - a[1]
    lo, hi = 0.0, 1.0
    for p, q in ((-dx, a[0] - x0), (dx, x1 - a[0]), (-dy, a[1] - y0), (dy, y1 - a[1])):
        if p == 0:
            if q < 0:
                return False
            continue
        t = q / p
        if p < 0:
            lo = max(lo, t)
        else:
            hi = min(hi, t)
        if lo > hi:
            return False
    return hi - lo > 1e-9


def on_edge(p: Point, r: Rect, *, slack: float = TOUCH) -> bool:
    """Whether point p lies on rectangle r's border (within ``slack``)."""
    x, y = p
    inside = r[0] - slack <= x <= r[0] + r[2] + slack and r[1] - slack <= y <= r[1] + r[3] + slack
    near = min(abs(x - r[0]), abs(x - r[0] - r[2]), abs(y - r[1]), abs(y - r[1] - r[3]))
    return inside and near <= slack


def problems(boxes: dict[str, Rect],
             edges: list[tuple[str, str, list[Point], list[Point]]]) -> list[str]:
    """Every way the drawing breaks the rules above, as text (empty: it reads right).

    ``edges``: (source box id, target box id, the line's points, the arrowhead's points with
    the tip first)."""
    out = []
    ids = sorted(boxes)
    for i, a in enumerate(ids):
        ra = boxes[a]
        for b in ids[i + 1:]:
            rb = boxes[b]
            if (ra[0] < rb[0] + rb[2] and rb[0] < ra[0] + ra[2]
                    and ra[1] < rb[1] + rb[3] and rb[1] < ra[1] + ra[3]):
                out.append(f"boxes {a} and {b} overlap")
    for u, v, line, arrow in edges:
        if not on_edge(line[0], boxes[u]):
            out.append(f"{u}->{v} does not start on {u}'s box: {line[0]}")
        if not on_edge(arrow[0], boxes[v]):
            out.append(f"{u}->{v}: the arrow's tip is not on {v}'s box: {arrow[0]}")
        segments = list(zip(line, line[1:])) + [(line[-1], arrow[0])]
        segments += [(arrow[k], arrow[(k + 1) % len(arrow)]) for k in range(len(arrow))]
        for n, r in boxes.items():
            if n in (u, v):
                continue
            for a, b in segments:
                if enters(a, b, r):
                    out.append(f"{u}->{v} passes through {n}'s box: {a} to {b}")
                    break
    return out


def _points(text: str) -> list[Point]:
    pairs = text.split()
    return [(float(p.split(",")[0]), float(p.split(",")[1])) for p in pairs]


def svg_problems(path: Path) -> tuple[list[str], int, int]:
    """Read a ``graph draw`` SVG's boxes and lines from the file: the problems, the boxes and
    the edges counted."""
    ns = {"s": "http://www.w3.org/2000/svg"}
    root = ET.parse(path).getroot()
    boxes: dict[str, Rect] = {}
    for g in root.iterfind(".//s:g[@class='n']", ns):
        r = g.find("s:rect", ns)
        assert r is not None
        boxes[g.attrib["id"]] = tuple(float(r.attrib[k]) for k in ("x", "y", "width", "height"))  # type: ignore[assignment]
    edges = []
    for g in root.iterfind(".//s:g[@class='e']", ns):
        line, arrow = g.find("s:polyline", ns), g.find("s:polygon", ns)
        assert line is not None and arrow is not None
        edges.append((g.attrib["data-u"], g.attrib["data-v"], _points(line.attrib["points"]),
                      _points(arrow.attrib["points"])))
    return problems(boxes, edges), len(boxes), len(edges)
