"""A concept graph laid out as the hierarchy it is: pains on top, each dependency level below
the one it serves.

Levels come from the graph's dependency depth, breadth first from the primitive pains: a goal
that relieves a pain (or restores a resource) of level L is at level L + 1, a resource a goal of
level L consumes is at level L + 1, and the abstract pain about a resource sits beside it. Within
a level, nodes are ordered by the mean position of what they serve (one barycentre pass, which
keeps a chain's edges short and uncrossed). Long chains wrap into columns of
:data:`ROWS_PER_COLUMN` levels, so a 1,000-level chain is a wide picture, not a 3,000-row strip.

Bounded for large graphs: at most ``max_nodes`` nodes are drawn (whole levels, top first) and at
most :data:`MAX_ROW` per level; what is left out is counted in :attr:`Layout.note`. Everything is
linear in the graph's size, never a force-directed iteration, so drawing cannot hang.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import networkx as nx

#: Nodes drawn at most (whole levels, from the top); the rest are counted in the note.
MAX_NODES = 400
#: Nodes drawn at most in one level; the rest of the level become one "+N more" node.
MAX_ROW = 40
#: Levels per column before a long chain wraps into the next column.
ROWS_PER_COLUMN = 40
#: Id of a level's "+N more" stand-in (never a concept node id: those have a ``kind:`` prefix).
MORE = "more"


@dataclass(frozen=True)
class Layout:
    """Where each drawn node goes, in drawing units (x right, y down), and what was left out."""

    pos: dict[str, tuple[float, float]]
    level: dict[str, int]
    edges: list[tuple[str, str]]
    width: float
    height: float
    levels: int  # levels in the whole graph (unreached nodes: one more)
    more: dict[str, int] = field(default_factory=dict)  # stand-in id -> nodes it stands for
    note: str = ""


def kind_of(graph: nx.DiGraph, node: str) -> str:
    """``pain``, ``abstract``, ``resource``, ``goal`` (or ``more`` for a stand-in)."""
    if node not in graph:
        return MORE
    data = graph.nodes[node]
    if data.get("kind") == "pain":
        return "pain" if data.get("primitive", True) else "abstract"
    return str(data.get("kind", "goal"))


def levels(graph: nx.DiGraph) -> dict[str, int]:
    """Each node's dependency level; nodes no primitive pain reaches get one level below all."""
    served: dict[str, list[str]] = defaultdict(list)  # node -> the nodes one level below it
    beside: dict[str, list[str]] = defaultdict(list)  # resource -> its abstract pains
    for u, v, data in graph.edges(data=True):
        kind = data.get("kind")
        if kind in ("relieves", "restores"):
            served[v].append(u)
        elif kind in ("consumes", "requires"):
            served[u].append(v)
        elif kind == "about":
            beside[v].append(u)
    level: dict[str, int] = {}
    frontier = [n for n in graph if kind_of(graph, n) == "pain"]
    for n in frontier:
        level[n] = 0
    depth = 0
    while frontier:
        nxt: list[str] = []
        for n in frontier:
            for a in beside.get(n, ()):
                if a not in level:
                    level[a] = depth
            for m in served.get(n, ()):
                if m not in level:
                    level[m] = depth + 1
                    nxt.append(m)
        frontier = nxt  # each node enters once: it gets its level when first met
        depth += 1
    rest = [n for n in graph if n not in level]
    bottom = max(level.values(), default=-1) + 1
    for n in rest:
        level[n] = bottom
    return level


def layout(graph: nx.DiGraph, *, max_nodes: int = MAX_NODES, max_row: int = MAX_ROW) -> Layout:
    """The layered positions of ``graph``'s drawn nodes, capped as the module says."""
    level = levels(graph)
    rows: dict[int, list[str]] = defaultdict(list)
    for n in graph:  # graph order: the order things were learned
        rows[level[n]].append(n)
    n_levels = max(rows, default=-1) + 1
    parents: dict[str, list[str]] = defaultdict(list)
    for u, v, data in graph.edges(data=True):
        kind = data.get("kind")
        if kind in ("relieves", "restores", "about"):
            parents[u].append(v)
        elif kind in ("consumes", "requires"):
            parents[v].append(u)
    drawn_rows: list[list[str]] = []
    more: dict[str, int] = {}
    drawn = 0
    order: dict[str, float] = {}
    cut_levels = 0
    for lv in range(n_levels):
        row = rows.get(lv, [])
        if drawn and drawn + min(len(row), max_row + 1) > max_nodes:
            cut_levels = n_levels - lv
            break

        def centre(n: str) -> float:
            seen = [order[p] for p in parents.get(n, ()) if p in order]
            return sum(seen) / len(seen) if seen else float("inf")

        row = [n for _, _, n in sorted((centre(n), i, n) for i, n in enumerate(row))]
        if len(row) > max_row:
            stand_in = f"{MORE}:{lv}"
            more[stand_in] = len(row) - max_row
            row = row[:max_row] + [stand_in]
        span = max(len(row) - 1, 1)
        for i, n in enumerate(row):
            order[n] = i / span
        drawn_rows.append(row)
        drawn += len(row)
    col_width = [0.0] * ((len(drawn_rows) - 1) // ROWS_PER_COLUMN + 1)
    for i, row in enumerate(drawn_rows):
        c = i // ROWS_PER_COLUMN
        col_width[c] = max(col_width[c], float(len(row)))
    col_x = [0.0]
    for w in col_width[:-1]:
        col_x.append(col_x[-1] + w + 1.0)
    pos: dict[str, tuple[float, float]] = {}
    for i, row in enumerate(drawn_rows):
        c = i // ROWS_PER_COLUMN
        pad = (col_width[c] - len(row)) / 2
        for j, n in enumerate(row):
            pos[n] = (col_x[c] + pad + j + 0.5, float(i % ROWS_PER_COLUMN) + 0.5)
    edges = [(u, v) for u, v in graph.edges if u in pos and v in pos]
    left = graph.number_of_nodes() - sum(1 for n in pos if n in graph)
    notes = []
    if cut_levels:
        notes.append(
            f"{left:,} of {graph.number_of_nodes():,} nodes not drawn: the first "
            f"{len(drawn_rows):,} of {n_levels:,} levels are shown (at most {max_nodes:,} nodes)"
        )
    elif left:
        notes.append(f"{left:,} nodes not drawn (at most {max_row:,} per level)")
    if more and cut_levels:
        notes.append(f"levels wider than {max_row:,} nodes end in a '+N more' node")
    width = col_x[-1] + col_width[-1] if drawn_rows else 1.0
    height = float(min(len(drawn_rows), ROWS_PER_COLUMN)) or 1.0
    return Layout(pos, {n: level.get(n, -1) for n in pos}, edges, width, height, n_levels,
                  more, "; ".join(notes))


def label_of(graph: nx.DiGraph, node: str, lay: Layout) -> str:
    """A node's display text (a stand-in's is ``+N more``)."""
    if node in lay.more:
        return f"+{lay.more[node]:,} more"
    return str(graph.nodes[node].get("label", node))
