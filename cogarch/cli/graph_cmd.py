"""``cogarch graph show|check|export|draw``: read a concept graph, compare it with a scenario's
rules, convert it between formats, draw it."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx
import typer
from rich.text import Text
from rich.tree import Tree

from cogarch.cli import tables
from cogarch.cli.common import console, err_console, flags
from cogarch.files.paths import check_writable
from cogarch.cli.app import command_app

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

graph_app = typer.Typer(
    help="Read, check, convert and draw concept graphs (.json, .graphml, .gexf; export also .dot, "
    ".mmd; draw .svg, .png, .html).",
    no_args_is_help=True,
)
app.add_typer(graph_app, name="graph")

STATUS_STYLE = {"learned": "green", "missing": "yellow", "wrong": "bold red"}


def _weight(data: dict) -> str:
    return f"w={data.get('weight', 0.0):.2f}"


def _consumed(graph: nx.DiGraph, goal: str) -> list[tuple[str, dict]]:
    return [(v, d) for _, v, d in graph.out_edges(goal, data=True) if d.get("kind") == "consumes"]


def _serving(graph: nx.DiGraph, node: str, kind: str) -> list[tuple[str, dict]]:
    """Goals with a ``kind`` edge into ``node``, best weight first."""
    found = [(u, d) for u, _, d in graph.in_edges(node, data=True) if d.get("kind") == kind]
    return sorted(found, key=lambda x: (-x[1].get("weight", 0.0), x[0]))


def _resource_text(graph: nx.DiGraph, res: str, data: dict) -> Text:
    """``consumes money w=0.71 | lack of money b=1.00`` (the abstract pain, if any)."""
    text = Text(f"consumes {graph.nodes[res].get('label', res)} {_weight(data)}", style="blue")
    abstract = f"abstract:{res.partition(':')[2]}"
    if abstract in graph:
        a = graph.nodes[abstract]
        text.append(" | ", style="dim")
        text.append(f"{a.get('label', abstract)} b={a.get('bias', 0.0):.2f}", style="magenta")
    return text


#: Deepest nesting drawn; a deeper chain continues in a tree of its own (numbered), so each
#: printed line stays short and the output grows linearly with the graph.
MAX_TREE_DEPTH = 40


def _goal_label(graph: nx.DiGraph, goal: str, data: dict, kind: str) -> tuple[Text, list]:
    """A goal's line (with its consumed resource when it has one) and what it consumes."""
    consumed = _consumed(graph, goal)
    label = Text(graph.nodes[goal].get("label", goal), style="bold green")
    label.append(f" {kind} {_weight(data)}", style="dim")
    if len(consumed) == 1:
        label.append(" | ", style="dim")
        label.append_text(_resource_text(graph, *consumed[0]))
    return label, consumed


@dataclass
class _TreeWalk:
    """One drawing's state: the nodes seen, the goals drawn in full, the chains continued in a
    tree of their own, and the stack of (parent, goal, edge data, kind, depth) to draw."""

    graph: nx.DiGraph
    seen: set[str] = field(default_factory=set)
    expanded: set[str] = field(default_factory=set)
    more: list[tuple[str, dict, str]] = field(default_factory=list)
    stack: list[tuple[Tree, str, dict, str, int]] = field(default_factory=list)

    def push_restorers(self, sub: Tree, res: str, depth: int) -> None:
        restorers = _serving(self.graph, res, "restores")
        if not restorers:
            name = self.graph.nodes[res].get("label", res)
            sub.add(Text(f"nothing known restores {name}", style="dim"))
        for g2, rdata in reversed(restorers):
            self.stack.append((sub, g2, rdata, "restores", depth + 1))

    def drain(self) -> None:
        """Draw every goal on the stack, and what it pushes, depth first."""
        graph = self.graph
        while self.stack:
            parent, goal, data, kind, depth = self.stack.pop()
            self.seen.add(goal)
            label, consumed = _goal_label(graph, goal, data, kind)
            for res, _ in consumed:
                self.seen.update((res, f"abstract:{res.partition(':')[2]}"))
            if goal in self.expanded:
                label.append(" (shown above)", style="dim")
                parent.add(label)
                continue
            if depth > MAX_TREE_DEPTH:
                number = len(self.more) + 1
                parent.add(Text(f"... continued in [{number}]", style="dim"))
                self.more.append((goal, data, kind))
                continue
            self.expanded.add(goal)
            branch = parent.add(label)
            subs = [
                (res, branch if len(consumed) == 1 else branch.add(_resource_text(graph, res, d)))
                for res, d in consumed
            ]
            for res, sub in reversed(subs):
                self.push_restorers(sub, res, depth)


def graph_tree(graph: nx.DiGraph, *, title: str) -> tuple[Tree, list[str]]:
    """The tree from each primitive pain down, and the nodes no pain reaches.

    Each goal is drawn in full once; where it appears again (a goal serving two others, or a
    cycle) its line says ``(shown above)`` and its subtree is not repeated, so the output is
    linear in the graph. Built with an explicit stack: no recursion limit on long chains.
    A goal's consumed resource is shown on its own line (one tree level per chain level); only
    a goal consuming several resources gets one branch per resource.
    """
    root = Tree(Text(title, style="bold"))
    walk = _TreeWalk(graph)
    pains = [n for n, d in graph.nodes(data=True) if d.get("kind") == "pain" and d.get("primitive")]
    for pain in pains:
        walk.seen.add(pain)
        branch = root.add(Text(f"pain {graph.nodes[pain].get('label', pain)}", style="bold red"))
        goals = _serving(graph, pain, "relieves")
        if not goals:
            branch.add(Text("nothing known relieves it", style="dim"))
        for goal, data in reversed(goals):
            walk.stack.append((branch, goal, data, "relieves", 1))
        walk.drain()
    done = 0
    while done < len(walk.more):
        goal, data, kind = walk.more[done]
        done += 1
        cont = root.add(Text(f"[{done}] continued", style="bold"))
        walk.stack.append((cont, goal, data, kind, 1))
        walk.drain()
    return root, [n for n in graph.nodes if n not in walk.seen]


@graph_app.command("show")
def show(
    path: Path = typer.Argument(..., help="A concept graph (.json, .graphml, .gexf)."),
) -> None:
    """Print a graph as a tree: each primitive pain, the goals relieving it, the resources they
    consume and the goals restoring those."""
    from cogarch.graphio import read_graph

    graph = read_graph(path)
    scenario = graph.graph.get("scenario") or "unknown scenario"
    tree, unreached = graph_tree(
        graph,
        title=f"{path}: {scenario}, {graph.number_of_nodes()} nodes, "
        f"{graph.number_of_edges()} edges",
    )
    console.print(tree)
    if unreached:
        console.print(Text("not reached from a pain: ", style="dim") + Text(", ".join(unreached)))


@graph_app.command("check")
def check(
    path: Path = typer.Argument(..., help="A concept graph (.json, .graphml, .gexf)."),
    scenario: str = typer.Argument(
        ..., help="The scenario whose rules the graph is checked against: a file (.yaml) or a "
        "built-in chain paper-N."
    ),
) -> None:
    """Compare a graph with a scenario's rules: each rule learned, missing or wrong, and the
    extra edges. Exit 0 when every rule is learned, 1 when not, 2 on bad input."""
    from cogarch.concepts.evaluation import coverage
    from cogarch.graphio import read_graph
    from cogarch.cli.common import agent_models
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.world.rules import compile_rules

    graph = read_graph(path)
    sc = resolve_scenario(scenario, agent_models=agent_models)
    rules = compile_rules(sc)
    learned_on = graph.graph.get("scenario")
    if learned_on and learned_on != sc.name:
        err_console.print(
            f"note: {path} was learned on {learned_on!r}, checked against "
            f"{sc.name!r}; nodes are matched by name",
            highlight=False,
        )
    cov = coverage(graph, rules)
    table = tables.table("rule", "status", "detail", title=f"{path} against {sc.name}")
    for rc in cov.rules:
        detail = "; ".join(
            f"{what}: {', '.join(items)}"
            for what, items in (("wrong", rc.wrong), ("missing", rc.missing))
            if items
        )
        table.add_row(rc.rule, Text(rc.status, style=STATUS_STYLE[rc.status]), detail)
    console.print(table)
    n_ok = sum(rc.status == "learned" for rc in cov.rules)
    console.print(f"{n_ok} of {len(cov.rules)} rules learned", highlight=False)
    if cov.extra:
        n = len(cov.extra)
        console.print(f"{n} extra edge{'s' if n > 1 else ''} (match no rule):", highlight=False)
        for e in cov.extra:
            console.print(f"  {e}", highlight=False)
    if not cov.complete:
        raise typer.Exit(1)


@graph_app.command("export")
def export(
    path: Path = typer.Argument(..., help="A concept graph (.json, .graphml, .gexf)."),
    out: Path = typer.Argument(
        ..., help="Output; the format is the suffix: .json .graphml .gexf .dot .mmd."
    ),
) -> None:
    """Convert a concept graph to another format (written atomically)."""
    from cogarch.graphio import graph_format, read_graph, write_graph

    fmt = graph_format(out)
    with flags(out="OUT"):  # an argument, not a flag
        check_writable(out, "out")
    graph = read_graph(path)
    write_graph(graph, out)
    console.print(
        f"wrote {out} ({fmt.summary}: {graph.number_of_nodes()} nodes, "
        f"{graph.number_of_edges()} edges)",
        highlight=False,
    )


@graph_app.command("draw")
def draw(
    path: Path = typer.Argument(..., help="A concept graph (.json, .graphml, .gexf)."),
    out: Path = typer.Argument(..., help="The picture; the format is the suffix: .svg .png .html."),
    max_nodes: int = typer.Option(
        400, "--max-nodes", help="Draw at most this many nodes (whole levels, from the top); "
        "the rest are counted in a note on the picture.",
    ),
) -> None:
    """Draw a concept graph as its hierarchy: pains at the top, each dependency level below the
    one it serves (written atomically)."""
    from cogarch.errors import UsageError
    from cogarch.graphio import read_graph
    from cogarch.report.draw import DRAW_SUFFIXES, draw_graph

    if out.suffix.lower() not in DRAW_SUFFIXES:
        raise UsageError(
            f"{out}: unknown picture format {out.suffix or '(no suffix)'!r} "
            f"(known: {', '.join(DRAW_SUFFIXES)})"
        )
    if not 1 <= max_nodes <= 100_000:
        raise UsageError(f"--max-nodes {max_nodes}: must be 1 to 100,000")
    with flags(out="OUT"):
        check_writable(out, "out")
    graph = read_graph(path)
    lay = draw_graph(graph, out, source=str(path), max_nodes=max_nodes)
    drawn = sum(1 for n in lay.pos if n in graph)
    console.print(
        f"wrote {out} ({drawn:,} of {graph.number_of_nodes():,} nodes, {lay.goal_levels:,} "
        f"goal level{'s' if lay.goal_levels != 1 else ''} in {lay.rows:,} rows"
        + (f"; {lay.note}" if lay.note else "") + ")",
        highlight=False, markup=False,
    )
