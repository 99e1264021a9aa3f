"""``--load-graph`` / ``--save-graph`` of ``cogarch run``: checked before the run, applied at
its edges (warm start right after reset; the graph written only after the run succeeds)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import networkx as nx

from cogarch.cli.common import check_writable
from cogarch.errors import UsageError

#: Ignored node ids listed in the warm-start note; the rest are counted.
SHOW_IGNORED = 8


@dataclass(frozen=True)
class GraphOptions:
    load: Path | None = None
    graph: nx.DiGraph | None = None  # the graph read from ``load``
    save: Path | None = None

    @classmethod
    def from_flags(cls, *, load: Path | None, save: Path | None, agent: str) -> GraphOptions:
        """Check both paths and read the warm-start graph (bad files fail here, before the run)."""
        from cogarch.agents import agent_entry
        from cogarch.graphio import graph_format, read_graph

        graph = None
        if save is not None:
            graph_format(save)
            check_writable(save, "save_graph")
        if load is not None:
            cls_, _ = agent_entry(agent).classes()
            if not callable(getattr(cls_, "warm_start", None)):
                raise UsageError(f"--load-graph: agent {agent!r} cannot start from a concept "
                                 f"graph (agents that can: those with a warm_start method, "
                                 f"e.g. ml)")
            graph = read_graph(load)
        return cls(load=load, graph=graph, save=save)

    def prepare(
        self, note: Callable[[str], None], *, attach: Callable[[object], None] | None = None
    ) -> Callable[[object], None]:
        """The runner's ``prepare`` hook: check the agent has a graph, warm-start it, then
        hand it to ``attach`` (the live dashboard, for the graph size)."""

        def hook(agent: object) -> None:
            if attach is not None:
                attach(agent)
            if self.save is not None and not hasattr(agent, "concept_graph"):
                name = getattr(agent, "name", "?")
                raise UsageError(f"--save-graph: agent {name!r} keeps no concept graph")
            if self.graph is not None:
                result = agent.warm_start(self.graph)  # type: ignore[attr-defined]
                if getattr(result, "matched", 0) == 0 and graph_size(self.graph) > 0:
                    raise UsageError(
                        f"--load-graph {self.load}: nothing in it names anything in this "
                        f"scenario ({describe_warm_start(self.load, self.graph, result)}); "
                        "a graph learned on another world cannot start this one"
                    )
                note(describe_warm_start(self.load, self.graph, result))

        return hook

    def save_result(self, graph: nx.DiGraph | None) -> None:
        from cogarch.graphio import write_graph

        if self.save is not None and graph is not None:
            write_graph(graph, self.save)


def graph_size(graph: nx.DiGraph) -> int:
    """Nodes plus edges: what a warm start can copy."""
    return graph.number_of_nodes() + graph.number_of_edges()


def describe_warm_start(path: Path | None, graph: nx.DiGraph, result: object) -> str:
    """``warm start from P (learned on S): copied N of its T nodes and edges, M ignored (not in
    this scenario): ...``."""
    matched = getattr(result, "matched", 0)
    ignored = tuple(getattr(result, "ignored", ()))
    learned_on = graph.graph.get("scenario") or "an unnamed scenario"
    total = graph_size(graph)
    text = (f"warm start from {path} (learned on {learned_on}): copied {matched} of its "
            f"{total} nodes and edges")
    known = total - matched - len(ignored)
    if known > 0:  # e.g. the primitive pains, which every agent starts with
        text += f" ({known} already known)"
    if ignored:
        shown = ", ".join(ignored[:SHOW_IGNORED])
        more = f" and {len(ignored) - SHOW_IGNORED} more" if len(ignored) > SHOW_IGNORED else ""
        text += f", {len(ignored)} ignored (not in this scenario): {shown}{more}"
    return text
