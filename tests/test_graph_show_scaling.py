"""graph show draws each goal once: linear output on DAGs with alternatives, no recursion limit."""

from __future__ import annotations

import networkx as nx
import pytest
from rich.console import Console

from cogarch.cli.graph_cmd import MAX_TREE_DEPTH, graph_tree
from cogarch.concepts import add_edge, add_node
from cogarch.concepts.evaluation import truth_graph
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World


def render(graph: nx.DiGraph) -> list[str]:
    console = Console(width=200, record=True, file=open("/dev/null", "w"))  # noqa: SIM115
    tree, _ = graph_tree(graph, title="g")
    console.print(tree)
    return console.export_text().splitlines()


def diamonds(levels: int) -> nx.DiGraph:
    """Each level's resource restored by two goals that both consume the next level's resource:
    2**levels root-to-leaf paths, 2*levels goals."""
    g = nx.DiGraph(format="cogarch-concepts", version=1, scenario="diamonds")
    add_node(g, "pain:hunger")
    add_edge(g, "goal:Eat@Food", "pain:hunger", "relieves", weight=1.0)
    add_edge(g, "goal:Eat@Food", "resource:r0", "consumes", weight=1.0)
    for i in range(levels):
        for side in ("A", "B"):
            goal = f"goal:M{side}{i}@S{i}"
            add_edge(g, goal, f"resource:r{i}", "restores", weight=1.0)
            add_edge(g, goal, f"resource:r{i + 1}", "consumes", weight=1.0)
    return g


def test_a_diamond_graph_draws_each_goal_once():
    # Before: every path was drawn; 33 diamonds printed hundreds of thousands of lines.
    lines = render(diamonds(33))
    assert len(lines) < 4 * 66 + 10
    for i in range(1, 33):  # MA0 and MB0 serve only Eat@Food
        drawn = [ln for ln in lines if f"MA{i}@S{i} restores" in ln]
        assert len(drawn) == 2 and sum("(shown above)" in ln for ln in drawn) == 1


def test_a_cycle_is_a_reference_not_a_loop():
    g = diamonds(1)
    add_edge(g, "goal:MA0@S0", "resource:r1", "restores", weight=1.0)  # r1 <- MA0 <- r1
    assert any("(shown above)" in ln for ln in render(g))


@pytest.mark.slow
def test_a_1000_level_chain_has_no_recursion_limit_and_bounded_indentation():
    graph = truth_graph(World(chain_scenario(1000)).rules)
    lines = render(graph)
    goals = [ln for ln in lines if " restores " in ln or " relieves " in ln]
    assert len(goals) == 1000
    assert max(len(ln) for ln in lines) < 4 * (MAX_TREE_DEPTH + 3) + 120
    assert any("continued in [1]" in ln for ln in lines)
