"""Calibration table of the built-in chains: oracle vs random tail pain, both modes.

    python tools/experiments/calibrate.py [--seeds 5]

The one criterion the shared world parameters (cogarch.scenario.builtin.CHAIN_DEFAULTS) had to
meet: with the oracle, tail pain at or below the pain threshold at every size in both modes,
while the random agent's is far above it. Prints a markdown table (docs/calibration.md).
"""

from __future__ import annotations

import argparse
import statistics

from cogarch.run.loop import run
from cogarch.scenario.model import MODES
from cogarch.scenario.builtin import CHAIN_DEFAULTS, PAPER_LEVELS, chain_scenario


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--seeds", type=int, default=5, help="seeds 1..K (default 5)")
    args = ap.parse_args()
    seeds = range(1, args.seeds + 1)
    print(f"World parameters: {CHAIN_DEFAULTS}; threshold {CHAIN_DEFAULTS['threshold']}; "
          f"seeds 1-{args.seeds}; mean (min-max) of tail pain over seeds.\n")
    print("| scenario | steps | mode | oracle tail pain | random tail pain | criterion |")
    print("|---|---:|---|---|---|---|")
    for n in PAPER_LEVELS:
        for mode in MODES:
            sc = chain_scenario(n, mode=mode)
            cells, tails = [], {}
            for agent in ("oracle", "random"):
                t = [run(sc, agent, seed=s).record["tail_pain"] for s in seeds]
                tails[agent] = t
                cells.append(f"{statistics.mean(t):.3f} ({min(t):.3f}-{max(t):.3f})")
            ok = max(tails["oracle"]) <= sc.pains["hunger"].threshold < min(tails["random"])
            print(f"| paper-{n} | {sc.steps:,} | {mode} | {cells[0]} | {cells[1]} | "
                  f"{'met' if ok else 'NOT met'} |")


if __name__ == "__main__":
    main()
