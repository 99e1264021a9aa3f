"""Compare a learned concept graph with the rule table (the agent never reads the rules).

A rule is *learned* when the graph holds each of its edges (relieves / restores / consumes) with
the right kind and weight > 0, and an abstract pain ``about`` each resource it consumes. Edges of
the graph that match no rule are *extra*. A rule is *wrong* when its goal has an edge of the
wrong kind to a node the rule touches (e.g. ``restores`` where the rule ``consumes``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from cogarch.concepts import (
    abstract_id,
    add_edge,
    add_node,
    goal_id,
    new_graph,
    pain_id,
    resource_id,
)
from cogarch.concepts.graph import EdgeKind
from cogarch.world import Rule, RuleTable


@dataclass(frozen=True)
class RuleCheck:
    rule: str  # "Motor@Sensor"
    status: str  # "learned" | "missing" | "wrong"
    missing: tuple[str, ...] = ()
    wrong: tuple[str, ...] = ()


@dataclass(frozen=True)
class Coverage:
    rules: tuple[RuleCheck, ...]
    extra: tuple[str, ...] = field(default=())

    @property
    def complete(self) -> bool:
        return all(r.status == "learned" for r in self.rules)


def required_edges(rules: RuleTable, rule: Rule) -> list[tuple[str, str, EdgeKind]]:
    """The (u, v, kind) edges a graph must hold for ``rule`` to count as learned."""
    goal = goal_id(rules.motors[rule.motor], rules.sensors[rule.sensor])
    out: list[tuple[str, str, EdgeKind]] = []
    if rule.relieves is not None:
        out.append((goal, pain_id(rules.pains[rule.relieves]), "relieves"))
    if rule.restores is not None:
        out.append((goal, resource_id(rules.resources[rule.restores]), "restores"))
    for kind, inputs in (("consumes", rule.consumes), ("requires", rule.requires)):
        for c in inputs:
            res = rules.resources[c]
            out.append((goal, resource_id(res), kind))  # type: ignore[arg-type]
            out.append((abstract_id(res), resource_id(res), "about"))
    return out


def truth_graph(rules: RuleTable) -> nx.DiGraph:
    """The true dependency graph of a rule table, in the concept-graph schema (weights 1).

    It holds exactly the :func:`required_edges` of every rule, so it has an abstract pain for
    every consumed resource. The oracle plans on it; evaluation compares learned graphs with it.
    """
    g = new_graph()
    for p in rules.pains:
        add_node(g, pain_id(p))
    for r in rules.resources:
        add_node(g, resource_id(r))
    for rule in rules.rules:
        add_node(g, goal_id(rules.motors[rule.motor], rules.sensors[rule.sensor]))
        for u, v, kind in required_edges(rules, rule):
            add_edge(g, u, v, kind, weight=1.0)
    return g


def _holds(graph: nx.DiGraph, u: str, v: str, kind: str) -> bool:
    d = graph.get_edge_data(u, v)
    return d is not None and d.get("kind") == kind and d.get("weight", 0.0) > 0.0


def coverage(graph: nx.DiGraph, rules: RuleTable) -> Coverage:
    """Each rule learned, missing or wrong, and the graph's extra edges."""
    checks = []
    expected: set[tuple[str, str]] = set()
    for rule in rules.rules:
        req = required_edges(rules, rule)
        expected |= {(u, v) for u, v, _ in req}
        missing = tuple(f"{u} -{k}-> {v}" for u, v, k in req if not _holds(graph, u, v, k))
        wrong = tuple(
            f"{u} -{graph.edges[u, v]['kind']}-> {v} (expected {k})"
            for u, v, k in req
            if graph.has_edge(u, v) and graph.edges[u, v].get("kind") != k
        )
        status = "wrong" if wrong else ("missing" if missing else "learned")
        checks.append(RuleCheck(rules.label(rule.action), status, missing, wrong))
    extra = tuple(
        sorted(f"{u} -{d.get('kind')}-> {v}" for u, v, d in graph.edges(data=True)
               if (u, v) not in expected and d.get("weight", 0.0) > 0.0)
    )
    return Coverage(tuple(checks), extra)


class LearnedAllTracker:
    """Finds the first step at which a graph holds every rule, re-checking only on change.

    The convention of ``learned_all_at`` everywhere: the 0-based index of the step after which
    the graph first holds every rule, the ``N`` of that step's ``step N`` line in the trace, the
    same count as ``converged_at``; 0 when the graph is complete before the first step (a warm
    start from a complete graph)."""

    def __init__(self, rules: RuleTable) -> None:
        self._required = [e for r in rules.rules for e in required_edges(rules, r)]
        self._revision: int | None = None
        self.learned_all_at: int | None = None

    def update(self, graph: nx.DiGraph, revision: int, step: int) -> None:
        """Call after step ``step`` (0-based; call with 0 before the first step as well)."""
        if self.learned_all_at is not None or revision == self._revision:
            return
        self._revision = revision
        if all(_holds(graph, u, v, k) for u, v, k in self._required):
            self.learned_all_at = step
