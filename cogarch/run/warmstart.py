"""Warm start: an agent that begins a run from a concept graph exported earlier.

The graph is read and the agent's capability checked before the run (bad files fail first);
:meth:`WarmStart.prepare` is then the runner's ``prepare`` hook, applied right after the
agent's reset. Used by ``cogarch run --load-graph`` and by any library caller (compare, sweep,
tools) alike. Errors are :class:`~cogarch.errors.FieldError` of field ``load_graph``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import networkx as nx

from cogarch.agents import agent_entry, capabilities
from cogarch.errors import FieldError

#: Ignored node ids listed in the warm-start note; the rest are counted.
SHOW_IGNORED = 8
FIELD = "load_graph"


@dataclass(frozen=True)
class WarmStart:
    """A concept graph to start agent runs from, and where it was read."""

    graph: nx.DiGraph
    path: Path | None = None
    #: SHA-256 of the file read (None for a graph given in memory): a checkpoint binds to it.
    digest: str | None = None

    @classmethod
    def read(cls, path: Path, *, agent: str) -> WarmStart:
        """Read ``path`` for agent ``agent`` (refused if that agent cannot warm-start)."""
        from cogarch.graphio import read_graph_digest

        cls_, _ = agent_entry(agent).classes()
        if not capabilities(cls_).warm_start:
            raise FieldError(
                FIELD,
                f"agent {agent!r} cannot start from a concept graph (agents that can: those "
                "with a warm_start method, e.g. ml)",
            )
        graph, digest = read_graph_digest(path)
        return cls(graph=graph, path=path, digest=digest)

    def apply(self, agent: object, note: Callable[[str], None]) -> None:
        """Copy the graph into ``agent`` (after its reset) and ``note`` what was copied.

        A graph that names nothing in this scenario is refused: it was learned on another
        world, and starting from it would silently start from nothing.
        """
        if not capabilities(agent).warm_start:
            name = getattr(agent, "name", "?")
            raise FieldError(FIELD, f"agent {name!r} cannot start from a concept graph")
        result = agent.warm_start(self.graph)  # type: ignore[attr-defined]
        text = describe_warm_start(self.path, self.graph, result)
        if getattr(result, "matched", 0) == 0 and graph_size(self.graph) > 0:
            raise FieldError(
                FIELD,
                f"nothing in it names anything in this scenario ({text}); a graph learned on "
                "another world cannot start this one",
                value=None if self.path is None else str(self.path),
            )
        note(text)

    def prepare(self, note: Callable[[str], None]) -> Callable[[object], None]:
        """The runner's ``prepare`` hook that applies this warm start."""
        return lambda agent: self.apply(agent, note)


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


__all__ = ["SHOW_IGNORED", "WarmStart", "describe_warm_start", "graph_size"]
