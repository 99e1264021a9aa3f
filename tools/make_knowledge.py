"""Regenerate the reference concept graphs in knowledge/: the ML agent on each shipped scenario.

    python tools/make_knowledge.py           # write knowledge/paper-6.json ... paper-18.json
    python tools/make_knowledge.py --check   # exit 1 if a committed graph is stale

Each graph is what ``cogarch run scenarios/NAME.yaml --agent ml --save-graph knowledge/NAME.json``
learns with the file's own steps, seed and mode, plus graph attributes that say how it was made
(agent, mode, seed, steps, learned_all_at, and a hash of the scenario), so a test can tell when
a scenario or the agent changed. tests/test_knowledge.py checks the committed files are current.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import networkx as nx

from cogarch import runspec
from cogarch.graphio import dumps_graph
from cogarch.runner import run
from cogarch.agents import parameter_models
from cogarch.scenario import Scenario, load_scenario
from cogarch.scenario.builtin import PAPER_LEVELS

ROOT = Path(__file__).resolve().parent.parent
AGENT = "ml"
SCENARIOS = tuple(f"paper-{n}" for n in PAPER_LEVELS)


def scenario_hash(sc: Scenario) -> str:
    """The scenario's content hash (the one of :mod:`cogarch.runspec`), first 16 digits."""
    return runspec.scenario_hash(sc)[:16]


def scenario_of(name: str) -> Scenario:
    return load_scenario(ROOT / "scenarios" / f"{name}.yaml", agent_models=parameter_models)


def learn(sc: Scenario, *, steps: int | None = None) -> nx.DiGraph:
    """The graph the ML agent learns on ``sc`` (its own seed and mode), with provenance."""
    result = run(sc, AGENT, steps=steps)
    assert result.graph is not None, "the ML agent keeps a concept graph"
    graph = result.graph.copy()
    graph.graph.update(
        scenario=sc.name,
        agent=AGENT,
        mode=result.record["mode"],
        seed=result.record["seed"],
        steps=result.record["steps"],
        learned_all_at=result.record["learned_all_at"],
        scenario_hash=scenario_hash(sc),
        generated_by="python tools/make_knowledge.py",
    )
    return graph


def expected_text(name: str) -> str:
    return dumps_graph(learn(scenario_of(name)), ".json")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--check", action="store_true", help="compare, do not write")
    args = ap.parse_args()
    stale = []
    for name in SCENARIOS:
        path = ROOT / "knowledge" / f"{name}.json"
        text = expected_text(name)
        if args.check:
            if not path.exists() or path.read_text(encoding="utf-8") != text:
                stale.append(str(path.relative_to(ROOT)))
            continue
        from cogarch.files import write_text_atomic

        write_text_atomic(path, text)
        print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        print("stale (run python tools/make_knowledge.py): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
