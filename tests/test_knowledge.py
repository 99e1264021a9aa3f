"""knowledge/*.json are current: regenerated from the shipped scenarios, they come out the same.

Every reference graph is cheap to relearn (a few seconds in all), so the test regenerates each
one in full rather than sampling.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.agents import parameter_models
from cogarch.concepts.evaluation import coverage
from cogarch.graphio import read_graph
from cogarch.paper import shipped
from cogarch.scenario import load_scenario
from cogarch.world.rules import compile_rules

ROOT = Path(__file__).resolve().parent.parent




@pytest.mark.parametrize("name", shipped.KNOWLEDGE_SCENARIOS)
def test_reference_graph_is_current(name):
    path = ROOT / "knowledge" / f"{name}.json"
    assert path.read_text(encoding="utf-8") == shipped.knowledge_text(ROOT, name), (
        f"{path.relative_to(ROOT)} is stale: run python tools/regen/make_knowledge.py"
    )


@pytest.mark.parametrize("name", shipped.KNOWLEDGE_SCENARIOS)
def test_reference_graph_reads_back_with_its_provenance(name):
    graph = read_graph(ROOT / "knowledge" / f"{name}.json")
    sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml", agent_models=parameter_models)
    assert graph.graph["scenario"] == name
    assert graph.graph["scenario_hash"] == shipped.short_hash(sc)
    assert (graph.graph["seed"], graph.graph["steps"], graph.graph["mode"]) == (
        sc.seed, sc.steps, sc.environment.mode)
    # learned_all_at is recorded exactly when the graph holds every rule.
    complete = coverage(graph, compile_rules(sc)).complete
    assert complete == (graph.graph["learned_all_at"] is not None)
