"""Tail pain and points of the learning curves, per agent, from a sweep folder's run files.

    python tools/experiments/curve_points.py                 # graded runs of runs/reproduce
    python tools/experiments/curve_points.py --work runs/x --mode normal --agents ml,q \
        --at 1000,5000

Reads only the runs the folder's manifest plans (a reproduction's folder may keep runs of an
earlier plan) and prints one Markdown table per scenario: mean tail pain with its min-max over
seeds, the mean moving average of P_p at the given steps and at the end, and the median wall
time per run (docs/deep-rl.md).
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

from cogarch.experiments.sweep import MANIFEST, RUNS

AGENTS = "ml@paper,ml@extended,ppo,dqn,dyna,q,falcon,falcon@cogarch-0.1,oracle,random"


def planned_records(work: Path) -> list[dict[str, Any]]:
    """The run records the manifest of ``work`` plans, in plan order."""
    ids = json.loads((work / MANIFEST).read_text(encoding="utf-8"))["runs"]
    return [json.loads((work / RUNS / f"{i}.json").read_text(encoding="utf-8")) for i in ids]


def table(records: list[dict[str, Any]], agents: list[str], at: list[int]) -> str:
    head = ["agent", "seeds", "tail pain", "min-max over seeds",
            *(f"at step {s:,}" for s in at), "at the end", "wall s per run"]
    lines = ["| " + " | ".join(head) + " |", "|---|" + "---:|" * (len(head) - 1)]
    for agent in agents:
        rs = [r for r in records if r["agent"] == agent]
        if not rs:
            continue
        tails = [r["tail_pain"] for r in rs]
        curves = [dict(map(tuple, r["pain_moving_average"])) for r in rs]
        points = [statistics.mean(c[s] for c in curves) if all(s in c for c in curves) else None
                  for s in (*at, rs[0]["steps"])]
        cells = [agent, str(len(rs)), f"{statistics.mean(tails):.4f}",
                 f"{min(tails):.4f}-{max(tails):.4f}",
                 *("-" if p is None else f"{p:.3f}" for p in points),
                 f"{statistics.median(r['elapsed_seconds'] for r in rs):,.0f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=Path("runs/reproduce"))
    ap.add_argument("--mode", default="graded")
    ap.add_argument("--agents", default=AGENTS)
    ap.add_argument("--at", default="2000,5000,10000", help="Steps of the curve to show.")
    args = ap.parse_args()
    records = [r for r in planned_records(args.work) if r["mode"] == args.mode]
    agents = args.agents.split(",")
    at = [int(s) for s in args.at.split(",")]
    for scenario in dict.fromkeys(r["scenario"] for r in records):
        rs = [r for r in records if r["scenario"] == scenario]
        print(f"{scenario} ({rs[0]['steps']:,} steps, {args.mode}):\n")
        print(table(rs, agents, at) + "\n")


if __name__ == "__main__":
    main()
