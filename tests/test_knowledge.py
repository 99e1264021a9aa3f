"""knowledge/*.json are current: regenerated from the shipped scenarios, they come out the same.

Every reference graph is cheap to relearn (a few seconds in all), so the test regenerates each
one in full rather than sampling.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from cogarch.evaluation import coverage
from cogarch.graphio import read_graph
from cogarch.world.rules import compile_rules

ROOT = Path(__file__).resolve().parent.parent


def _make_knowledge():
    path = ROOT / "tools" / "make_knowledge.py"
    spec = importlib.util.spec_from_file_location("make_knowledge", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


MAKE = _make_knowledge()


@pytest.mark.parametrize("name", MAKE.SCENARIOS)
def test_reference_graph_is_current(name):
    path = ROOT / "knowledge" / f"{name}.json"
    assert path.read_text(encoding="utf-8") == MAKE.expected_text(name), (
        f"{path.relative_to(ROOT)} is stale: run python tools/make_knowledge.py"
    )


@pytest.mark.parametrize("name", MAKE.SCENARIOS)
def test_reference_graph_reads_back_with_its_provenance(name):
    graph = read_graph(ROOT / "knowledge" / f"{name}.json")
    sc = MAKE.scenario_of(name)
    assert graph.graph["scenario"] == name
    assert graph.graph["scenario_hash"] == MAKE.scenario_hash(sc)
    assert (graph.graph["seed"], graph.graph["steps"], graph.graph["mode"]) == (
        sc.seed, sc.steps, sc.environment.mode)
    # learned_all_at is recorded exactly when the graph holds every rule.
    complete = coverage(graph, compile_rules(sc)).complete
    assert complete == (graph.graph["learned_all_at"] is not None)
