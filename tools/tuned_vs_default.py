"""Default against tuned parameters, from compare folders (``cogarch compare ... --out DIR``).

    python tools/tuned_vs_default.py --default runs/cmp-default-6 \\
        --tuned runs/cmp-tuned-rl-6 runs/cmp-tuned-ml-6 runs/cmp-tuned-mlx-6

Prints a Markdown table of each agent's tail pain (mean and sd over the folder's seeds) with
its default parameters and with tuned ones (``--params best.yaml``), and the best RL agent's
tail ratio to each ML preset and random's to the best RL agent, geometric mean [min-max] over
paired seeds, both ways. The folders must hold the same seeds (compare's --seeds K, base 0).
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from pathlib import Path

RL = ("q", "dyna", "falcon", "dqn", "ppo")
ML = ("ml", "ml@extended")


def tails(folder: Path) -> dict[str, dict[int, float]]:
    """agent -> seed -> tail pain, from the folder's summary.csv."""
    out: dict[str, dict[int, float]] = {}
    with open(folder / "summary.csv", newline="", encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            out.setdefault(row["agent"], {})[int(row["seed"])] = float(row["tail_pain"])
    return out


def spread(values: list[float]) -> str:
    return (f"{math.exp(sum(map(math.log, values)) / len(values)):.2f} "
            f"[{min(values):.2f}-{max(values):.2f}]")


def mean_sd(values: dict[int, float]) -> str:
    v = list(values.values())
    return f"{statistics.mean(v):.4f} ± {statistics.pstdev(v):.4f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--default", type=Path, required=True)
    ap.add_argument("--tuned", type=Path, nargs="+", required=True)
    args = ap.parse_args()
    default = tails(args.default)
    tuned: dict[str, dict[int, float]] = {}
    for folder in args.tuned:
        tuned.update(tails(folder))
    print("| agent | default: tail pain | tuned: tail pain | tuned / default |")
    print("|---|---:|---:|---:|")
    for agent in default:
        t = tuned.get(agent)
        ratio = "-" if t is None else (
            f"{statistics.mean(t.values()) / statistics.mean(default[agent].values()):.2f}"
        )
        print(f"| {agent} | {mean_sd(default[agent])} | "
              f"{'-' if t is None else mean_sd(t)} | {ratio} |")
    print()
    for label, src in (("default", default), ("tuned", {**default, **tuned})):
        rl = {a: statistics.mean(src[a].values()) for a in RL if a in src}
        best = min(rl, key=lambda a: rl[a])
        parts = [f"{label}: best RL is {best} ({rl[best]:.4f})"]
        for ml in ML:
            if ml in src:
                r = [src[best][s] / src[ml][s] for s in src[ml] if s in src[best]]
                parts.append(f"{best} / {ml} {spread(r)}")
        if "random" in default:
            r = [default["random"][s] / src[best][s] for s in src[best]]
            parts.append(f"random / {best} {spread(r)}")
        print("- " + "; ".join(parts))


if __name__ == "__main__":
    main()
