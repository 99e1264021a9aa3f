"""Concept graphs for the graph I/O, trace and CLI tests: the truth and a 'learned' one."""

from __future__ import annotations

import networkx as nx

from cogarch.concepts import add_edge, add_node
from cogarch.concepts.evaluation import truth_graph
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World


def paper6_truth() -> nx.DiGraph:
    g = truth_graph(World(chain_scenario(6)).rules)
    g.graph["scenario"] = "paper-6"
    return g


def learned_sample() -> nx.DiGraph:
    """A partly learned paper-6 graph with every kind of field a learner sets.

    Weights, counts and steps differ per edge; one rule is missing, one edge has the wrong kind,
    and one edge is extra, so checks have something to find.
    """
    g = nx.DiGraph(format="cogarch-concepts", version=1, scenario="paper-6", agent="ml", seed=3,
                 mode="graded")  # "mode" is also a key GEXF readers add: it must survive
    add_node(g, "pain:hunger")
    add_edge(g, "goal:Eat@Food", "pain:hunger", "relieves", weight=0.9375, created_at=3)
    add_edge(g, "goal:Eat@Food", "resource:food", "consumes", weight=0.5, created_at=3)
    add_edge(g, "abstract:food", "resource:food", "about", weight=1.0, created_at=4)
    g.nodes["abstract:food"]["bias"] = 0.75
    add_edge(g, "goal:Buy@Grocery", "resource:food", "restores", weight=0.61, created_at=40)
    add_edge(g, "goal:Buy@Grocery", "resource:money", "consumes", weight=0.25, created_at=41)
    add_edge(g, "abstract:money", "resource:money", "about", weight=1.0, created_at=41)
    add_edge(g, "goal:Withdraw@Bank", "resource:money", "consumes", weight=0.3, created_at=90)
    add_edge(g, "goal:Play@Food", "resource:food", "restores", weight=0.05, created_at=7)
    for i, (_, _, data) in enumerate(g.edges(data=True)):
        data["tries"], data["successes"] = 10 + i, i
    return g
