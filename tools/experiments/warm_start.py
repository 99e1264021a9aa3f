"""The warm-start experiment: does a graph learned on a smaller world make a larger one learn
sooner? The ML agent on TARGET, cold and warm-started from GRAPH, over seeds and both modes.

    python tools/experiments/warm_start.py   # knowledge/paper-6.json -> paper-10, seeds 1-5
    python tools/experiments/warm_start.py --graph G --target paper-14 --seeds 1-10

Each run is the same as
``cogarch run TARGET --agent ml --mode M --seed S [--load-graph GRAPH] --out r.json``;
the table gives learned_all_at per seed and the median (docs/trace-and-graphs.md).
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from cogarch.graphio import read_graph
from cogarch.run.loop import run
from cogarch.agents import parameter_models
from cogarch.scenario.builtin import resolve_scenario

ROOT = Path(__file__).resolve().parents[2]


def seeds_of(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def median(values: list[int | None]) -> str:
    """The median, counting a run that never learned everything as later than any that did."""
    keyed = sorted(values, key=lambda v: float("inf") if v is None else v)
    n = len(keyed)
    middle = keyed[(n - 1) // 2 : n // 2 + 1]
    if any(v is None for v in middle):
        return "never"
    return f"{statistics.median([v for v in middle if v is not None]):,g}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--graph", type=Path, default=ROOT / "knowledge" / "paper-6.json")
    ap.add_argument("--target", default="paper-10")
    ap.add_argument("--seeds", default="1-5")
    args = ap.parse_args()
    graph = read_graph(args.graph)
    sc = resolve_scenario(args.target, agent_models=parameter_models)
    seeds = seeds_of(args.seeds)
    print(f"ML agent on {sc.name} ({sc.steps:,} steps), warm start from {args.graph.name} "
          f"(learned on {graph.graph.get('scenario')}); learned_all_at by seed\n")
    print(f"| mode | start | {' | '.join(f'seed {s}' for s in seeds)} | median |")
    print(f"|---|---|{'---:|' * len(seeds)}---:|")
    for mode in ("graded", "normal"):
        for start in ("cold", "warm"):
            got = []
            for seed in seeds:
                prepare = (lambda a: a.warm_start(graph)) if start == "warm" else None
                rec = run(sc, "ml", mode=mode, seed=seed, prepare=prepare).record
                got.append(rec["learned_all_at"])
            cells = " | ".join("never" if v is None else f"{v:,}" for v in got)
            print(f"| {mode} | {start} | {cells} | {median(got)} |")


if __name__ == "__main__":
    main()
