"""``--load-graph`` / ``--save-graph`` of ``cogarch run``: checked before the run
(:class:`cogarch.cli.runplan.RunPlan`), applied at its edges (warm start right after reset,
:mod:`cogarch.run.warmstart`; the graph written only after the run succeeds)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import networkx as nx

from cogarch.errors import UsageError
from cogarch.run.warmstart import WarmStart


@dataclass(frozen=True)
class GraphOptions:
    warm: WarmStart | None = None  # the graph read from --load-graph (RunPlan.warm)
    save: Path | None = None

    def prepare(
        self, note: Callable[[str], None], *, attach: Callable[[object], None] | None = None
    ) -> Callable[[object], None]:
        """The runner's ``prepare`` hook: check the agent has a graph, warm-start it, then
        hand it to ``attach`` (the live dashboard, for the graph size)."""
        from cogarch.agents import capabilities

        def hook(agent: object) -> None:
            if attach is not None:
                attach(agent)
            if self.save is not None and not capabilities(agent).concept_graph:
                name = getattr(agent, "name", "?")
                raise UsageError(f"--save-graph: agent {name!r} keeps no concept graph")
            if self.warm is not None:
                self.warm.apply(agent, note)

        return hook

    def save_result(self, graph: nx.DiGraph | None) -> None:
        from cogarch.graphio import write_graph

        if self.save is not None and graph is not None:
            write_graph(graph, self.save)
