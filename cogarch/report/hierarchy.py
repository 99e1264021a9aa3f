"""A concept graph laid out as the hierarchy it is: pains on top, each dependency level below the
one it serves, in rows of slots.

Rows come from the graph's dependency depth, breadth first from the primitive pains: a goal
that relieves a pain (or restores a resource) of row R is in row R + 1, a resource a goal of row
R consumes is in row R + 1, and the abstract pain about a resource sits in the slot right
beside it (the pair moves as one), so an ``about`` edge joins two neighbours and passes nothing.

An edge that spans more than one row gets a waypoint in a slot of its own in every row between
(a Sugiyama-style dummy): its line runs down that free slot, never through a node. Within a row,
slots are ordered by the barycentre of their neighbours in the row above, then in the row below,
then above again (three sweeps: a chain's edges stay short and uncrossed). Each row is centred.
A long chain wraps into columns (:func:`columns_for`: as many as bring the picture nearest
:data:`ASPECT`, at most :data:`ROWS_PER_COLUMN` rows each), so it uses the drawing's width; an
edge from a column's last row to the next column's first is routed around both
(:mod:`cogarch.report.geometry`).

Bounded for large graphs: at most ``max_nodes`` nodes are drawn (whole rows, top first) and at
most :data:`MAX_ROW` per row; what is left out is counted in :attr:`Layout.note`. Everything is
linear in the graph's size times its depth, never a force-directed iteration, so drawing cannot
hang.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field

import networkx as nx

#: Nodes drawn at most (whole rows, from the top); the rest are counted in the note.
MAX_NODES = 400
#: Nodes drawn at most in one row; the rest of the row become one "+N more" node.
MAX_ROW = 40
#: Rows per column at most before a long chain wraps into the next column.
ROWS_PER_COLUMN = 40
#: A picture of at most this many rows is never wrapped.
MIN_WRAP_ROWS = 12
#: The width / height the wrapping aims at, and a slot's width in row heights (about).
ASPECT = 1.4
SLOT_IN_ROWS = 2.0
#: Empty slots between two columns (the lane a wrapped edge takes).
COLUMN_GAP = 0.6
#: Waypoints at most (slots of edges that span rows); an edge that would pass the bound is left
#: out and counted in the note.
MAX_WAYPOINTS = 2_000
#: Id of a row's "+N more" stand-in (never a concept node id: those have a ``kind:`` prefix).
MORE = "more"
#: Prefix of a waypoint's id (a slot an edge passes through; kept apart from the nodes by
#: identity, not by name).
WAYPOINT = "via"


@dataclass(frozen=True)
class Layout:
    """Where each drawn node goes, in layout units (x right in slots, y down in rows: a node's
    centre is at ``y = row in its column + 0.5``), each drawn edge's route, what was left out."""

    pos: dict[str, tuple[float, float]]
    level: dict[str, int]  # the node's row in the whole hierarchy (not wrapped)
    edges: list[tuple[str, str]]
    width: float
    height: float
    rows: int  # rows of the whole graph (unreached nodes: one more)
    goal_levels: int  # rows holding a goal a pain reaches: a chain of N rules has N
    #: each drawn edge's waypoints from its upper end to its lower end: (x, hierarchy row)
    routes: dict[tuple[str, str], list[tuple[float, int]]] = field(default_factory=dict)
    rows_per_column: int = ROWS_PER_COLUMN
    #: each column's left edge and width, in slots
    columns: list[tuple[float, float]] = field(default_factory=list)
    more: dict[str, int] = field(default_factory=dict)  # stand-in id -> nodes it stands for
    note: str = ""

    def place(self, row: int) -> tuple[int, float]:
        """The column of hierarchy row ``row`` and its y (centre) in that column."""
        return row // self.rows_per_column, row % self.rows_per_column + 0.5


def kind_of(graph: nx.DiGraph, node: str) -> str:
    """``pain``, ``abstract``, ``resource``, ``goal`` (or ``more`` for a stand-in)."""
    if node not in graph:
        return MORE
    data = graph.nodes[node]
    if data.get("kind") == "pain":
        return "pain" if data.get("primitive", True) else "abstract"
    return str(data.get("kind", "goal"))


def levels(graph: nx.DiGraph) -> dict[str, int]:
    """Each node's dependency row; nodes no primitive pain reaches get one row below all."""
    level = reached(graph)
    bottom = max(level.values(), default=-1) + 1
    return {**level, **{n: bottom for n in graph if n not in level}}


def reached(graph: nx.DiGraph) -> dict[str, int]:
    """The row of each node a primitive pain reaches (through what serves it, and the abstract
    pains beside those), breadth first."""
    served: dict[str, list[str]] = defaultdict(list)  # node -> the nodes one row below it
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
        frontier = nxt  # each node enters once: it gets its row when first met
        depth += 1
    return level


def columns_for(widths: list[int]) -> int:
    """How many columns the rows of these widths (in slots) wrap into: the count whose picture
    is nearest :data:`ASPECT` wide per high, at most :data:`ROWS_PER_COLUMN` rows each; a
    picture of :data:`MIN_WRAP_ROWS` rows or fewer is one column."""
    n = len(widths)
    if n <= MIN_WRAP_ROWS:
        return 1
    least = math.ceil(n / ROWS_PER_COLUMN)

    def misfit(k: int) -> float:
        per = math.ceil(n / k)
        wide = sum(max(widths[i:i + per]) for i in range(0, n, per))
        wide_px = (wide + COLUMN_GAP * (math.ceil(n / per) - 1)) * SLOT_IN_ROWS
        return abs(math.log(wide_px / per / ASPECT))

    return min(range(least, max(least, n // 4) + 1), key=lambda k: (misfit(k), k))


def layout(graph: nx.DiGraph, *, max_nodes: int = MAX_NODES, max_row: int = MAX_ROW) -> Layout:
    """The layered positions and edge routes of ``graph``'s drawn nodes, capped as the module
    says."""
    level = levels(graph)
    drawn = _drawn_rows(graph, level, max_nodes=max_nodes, max_row=max_row)
    rows = drawn.rows
    row_of = {n: r for r, row in enumerate(rows) for n in row}
    edges = [(u, v) for u, v in graph.edges if u in row_of and v in row_of and u != v]
    routed = _route(edges, row_of)
    for via, r in routed.via_rows.items():  # a waypoint takes a slot at its row's end
        rows[r].append(via)
    row_of.update(routed.via_rows)
    x_of = _slot_x(graph, rows, row_of, routed.chains)
    cols = _columns(rows, x_of)
    pos: dict[str, tuple[float, float]] = {}
    for r, row in enumerate(rows):
        c, y = r // cols.per, r % cols.per + 0.5
        for n in row:
            pos[n] = (cols.x[c] + x_of[n] - cols.lowest[c] + 0.5, y)
    routes = {e: [(pos[n][0], row_of[n]) for n in chain] for e, chain in routed.chains.items()}
    nodes = {n: p for n, p in pos.items() if n not in routed.via_rows}
    note = _note(graph, nodes, drawn, skipped=routed.skipped, max_nodes=max_nodes,
                 max_row=max_row)
    depth = reached(graph)
    goal_rows = {depth[n] for n in depth if kind_of(graph, n) == "goal"}
    width = cols.x[-1] + cols.widths[-1] if rows else 1.0
    height = float(min(len(rows), cols.per)) or 1.0
    return Layout(
        nodes, {n: level.get(n, -1) for n in nodes}, [e for e in edges if e in routed.chains],
        width, height, drawn.total, len(goal_rows), routes, cols.per,
        list(zip(cols.x, map(float, cols.widths), strict=True)), drawn.more, note,
    )


@dataclass(frozen=True)
class _Rows:
    """The rows drawn (top first, each in graph order) and what the caps left out."""

    rows: list[list[str]]
    more: dict[str, int]  # stand-in id -> nodes it stands for
    total: int  # rows of the whole graph
    cut: int  # rows not drawn, for max_nodes


def _drawn_rows(
    graph: nx.DiGraph, level: dict[str, int], *, max_nodes: int, max_row: int
) -> _Rows:
    """Whole rows from the top while they fit ``max_nodes``, each cut to ``max_row`` nodes and
    a "+N more" stand-in."""
    by_level: dict[int, list[str]] = defaultdict(list)
    for n in graph:  # graph order: the order things were learned
        by_level[level[n]].append(n)
    n_rows = max(by_level, default=-1) + 1
    rows: list[list[str]] = []
    more: dict[str, int] = {}
    drawn = 0
    cut_rows = 0
    for lv in range(n_rows):
        row = by_level.get(lv, [])
        if drawn and drawn + min(len(row), max_row + 1) > max_nodes:
            cut_rows = n_rows - lv
            break
        if len(row) > max_row:
            kept = _keep(graph, row, rows[-1] if rows else [], max_row)
            stand_in = f"{MORE}:{lv}"
            more[stand_in] = len(row) - max_row
            row = [*kept, stand_in]
        rows.append(list(row))
        drawn += len(row)
    return _Rows(rows=rows, more=more, total=n_rows, cut=cut_rows)


@dataclass(frozen=True)
class _Routes:
    """Each routed edge's slots from its upper end to its lower end, and its waypoints."""

    chains: dict[tuple[str, str], list[str]]
    via_rows: dict[str, int]  # waypoint -> its row, in the order they were made
    skipped: int  # edges left out for MAX_WAYPOINTS


def _route(edges: list[tuple[str, str]], row_of: dict[str, int]) -> _Routes:
    """A waypoint in each row an edge spans, while :data:`MAX_WAYPOINTS` lasts."""
    chains: dict[tuple[str, str], list[str]] = {}
    via_rows: dict[str, int] = {}
    budget, skipped = MAX_WAYPOINTS, 0
    for u, v in edges:
        top, bottom = (u, v) if row_of[u] <= row_of[v] else (v, u)
        span = max(0, row_of[bottom] - row_of[top] - 1)
        if span > budget:
            skipped += 1
            continue
        budget -= span
        chain = [top]
        for r in range(row_of[top] + 1, row_of[bottom]):
            via = f"{WAYPOINT}:{len(chains)}:{r}"
            via_rows[via] = r
            chain.append(via)
        chains[(u, v)] = [*chain, bottom]
    return _Routes(chains=chains, via_rows=via_rows, skipped=skipped)


def _slot_x(
    graph: nx.DiGraph,
    rows: list[list[str]],
    row_of: dict[str, int],
    chains: dict[tuple[str, str], list[str]],
) -> dict[str, float]:
    """Each slot's x: three barycentre sweeps (down, up, down) over the rows' units."""
    up: dict[str, list[str]] = defaultdict(list)  # slot -> its neighbours one row up
    down: dict[str, list[str]] = defaultdict(list)
    for chain in chains.values():
        for a, b in zip(chain, chain[1:], strict=False):
            if row_of[a] + 1 == row_of[b]:
                down[a].append(b)
                up[b].append(a)
    units = [_units(graph, row, row_of) for row in rows]
    x_of: dict[str, float] = {}
    for sweep, order in enumerate((range(len(rows)), range(len(rows) - 1, -1, -1),
                                   range(len(rows)))):
        near = down if sweep == 1 else up
        for r in order:
            units[r] = _sorted(units[r], near, x_of)
            _place(units[r], near, x_of)
    return x_of


@dataclass(frozen=True)
class _Columns:
    """The rows wrapped into columns: rows per column, each column's left, width and least x."""

    per: int
    x: list[float]
    widths: list[float]
    lowest: list[float]  # the least slot x of the column's own rows


def _columns(rows: list[list[str]], x_of: dict[str, float]) -> _Columns:
    """Columns side by side (:func:`columns_for`), :data:`COLUMN_GAP` apart."""
    per = math.ceil(len(rows) / columns_for([len(row) for row in rows])) if rows else 1
    n_cols = math.ceil(len(rows) / per) if rows else 1
    spans = []
    for c in range(n_cols):
        xs = [x_of[n] for r in range(c * per, min(len(rows), (c + 1) * per)) for n in rows[r]]
        spans.append((min(xs, default=0.0), max(xs, default=0.0)))
    col_w = [hi - lo + 1.0 for lo, hi in spans]
    col_x = [0.0]
    for w in col_w[:-1]:
        col_x.append(col_x[-1] + w + COLUMN_GAP)
    return _Columns(per=per, x=col_x, widths=col_w, lowest=[lo for lo, _ in spans])


def _note(
    graph: nx.DiGraph,
    nodes: dict[str, tuple[float, float]],
    drawn: _Rows,
    *,
    skipped: int,
    max_nodes: int,
    max_row: int,
) -> str:
    """What the picture leaves out, in words (empty when it shows everything)."""
    left = graph.number_of_nodes() - sum(1 for n in nodes if n in graph)
    notes = []
    if drawn.cut:
        notes.append(
            f"{left:,} of {graph.number_of_nodes():,} nodes not drawn: the first "
            f"{len(drawn.rows):,} of {drawn.total:,} rows are shown (at most {max_nodes:,} nodes)"
        )
    elif left:
        notes.append(f"{left:,} nodes not drawn (at most {max_row:,} per row)")
    if skipped:
        notes.append(f"{skipped:,} edges across many rows not drawn (at most "
                     f"{MAX_WAYPOINTS:,} waypoints)")
    if drawn.more and drawn.cut:
        notes.append(f"rows wider than {max_row:,} nodes end in a '+N more' node")
    return "; ".join(notes)


def _keep(graph: nx.DiGraph, row: list[str], above: list[str], max_row: int) -> list[str]:
    """The ``max_row`` nodes of a too-wide row that are drawn: those joined to the row above
    first (graph order otherwise), so the edges that are drawn are the ones that matter."""
    near = set(above)
    joined = [n for n in row if any(m in near for m in nx.all_neighbors(graph, n))]
    rest = [n for n in row if n not in set(joined)]
    return (joined + rest)[:max_row]


def _units(graph: nx.DiGraph, row: list[str], row_of: dict[str, int]) -> list[list[str]]:
    """A row's slots in groups that move together: a resource and the abstract pain about it
    (the pain right of it), every other slot alone."""
    glued: dict[str, str] = {}
    taken: set[str] = set()
    for n in row:
        if n in graph and kind_of(graph, n) == "abstract":
            for _, res, data in graph.out_edges(n, data=True):
                if (data.get("kind") == "about" and row_of.get(res) == row_of[n]
                        and res not in glued and kind_of(graph, res) == "resource"):
                    glued[res] = n
                    taken.add(n)
                    break
    return [[n, glued[n]] if n in glued else [n] for n in row if n not in taken]


def _sorted(units: list[list[str]], near: dict[str, list[str]],
            x_of: dict[str, float]) -> list[list[str]]:
    """Units by the mean x of their placed neighbours (a unit with none keeps its place)."""

    def key(i: int, unit: list[str]) -> tuple[float, int]:
        xs = [x_of[m] for n in unit for m in near.get(n, ()) if m in x_of]
        if xs:
            return (sum(xs) / len(xs), i)
        here = [x_of[n] for n in unit if n in x_of]
        return (sum(here) / len(here) if here else math.inf, i)

    return [u for _, u in sorted(((key(i, u), u) for i, u in enumerate(units)),
                                 key=lambda t: t[0])]


def _place(units: list[list[str]], near: dict[str, list[str]], x_of: dict[str, float]) -> None:
    """Slot x of each node of a row, in the row's order: each unit as near the mean x of its
    placed neighbours as one slot between neighbours allows, the row then shifted by the mean
    of what is left (a unit with no placed neighbour keeps its x, or follows the one before)."""
    wanted: list[float | None] = []
    for unit in units:
        xs = [x_of[m] - k for k, n in enumerate(unit) for m in near.get(n, ()) if m in x_of]
        here = [x_of[n] - k for k, n in enumerate(unit) if n in x_of]
        wanted.append(sum(xs) / len(xs) if xs else (sum(here) / len(here) if here else None))
    lefts: list[float] = []
    end = -math.inf
    for unit, want in zip(units, wanted, strict=True):
        x = (want if want is not None else end + 1.0) if end > -math.inf else (want or 0.0)
        x = max(x, end + 1.0)
        lefts.append(x)
        end = x + len(unit) - 1
    diffs = [w - x for w, x in zip(wanted, lefts, strict=True) if w is not None]
    shift = sum(diffs) / len(diffs) if diffs else -(end + lefts[0]) / 2 if lefts else 0.0
    for unit, x in zip(units, lefts, strict=True):
        for k, n in enumerate(unit):
            x_of[n] = x + shift + k


def label_of(graph: nx.DiGraph, node: str, lay: Layout) -> str:
    """A node's display text (a stand-in's is ``+N more``)."""
    if node in lay.more:
        return f"+{lay.more[node]:,} more"
    return str(graph.nodes[node].get("label", node))
