"""TD-FALCON beside the other agents on the paper's graded chains: the numbers in docs/td-falcon.md.

Runs every (levels, agent, seed) with the built-in scenarios, prints per-seed tail pain, the
mean over seeds, the RL/ML, RL/oracle and RL/random ratios of mean tail pain (same seeds), and
the moving average of P_p sampled every ``--every`` steps. ``--set key=value`` overrides one
TD-FALCON parameter (repeatable), for the settings compared in the doc.

    python tools/falcon_experiments.py --levels 6 10 --seeds 5 --jobs 2
    python tools/falcon_experiments.py --levels 6 --set discount=0.9 --agents falcon
    python tools/falcon_experiments.py --eat --seeds 10    # the one-level world of the tests
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from cogarch.agents import AGENTS, make_agent
from cogarch.agents.falcon import FalconParams
from cogarch.runspec import parse_overrides
from cogarch.metrics import moving_average
from cogarch.runner import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Scenario
from cogarch.world import World


def one(job: tuple[int, str, int, dict[str, Any], int | None, int]) -> dict[str, Any]:
    levels, agent, seed, overrides, steps, every = job
    sc = chain_scenario(levels, mode="graded", steps=steps)
    if agent == "falcon" and overrides:
        built = make_agent("falcon", params=FalconParams(**overrides), rules=World(sc).rules)
        res = run(sc, built, seed=seed)
    else:
        res = run(sc, agent, seed=seed)
    avg = moving_average(res.pain)
    extra = {"categories": res.agent.net.n} if agent == "falcon" else {}
    return {
        "levels": levels,
        "agent": agent,
        "seed": seed,
        "tail_pain": res.record["tail_pain"],
        "steps_per_second": res.record["steps_per_second"],
        "curve": [round(float(avg[t - 1]), 4) for t in range(every, len(avg) + 1, every)],
        **extra,
    }


def eat_when_hungry() -> Scenario:
    """One level (as in tests/test_falcon_agent.py): Eat@Food relieves hunger; 3 idle pairs."""
    return Scenario.model_validate(
        {
            "format": 1,
            "name": "eat-when-hungry",
            "steps": 3000,
            "sensors": ["Food", "Stone"],
            "motors": ["Eat", "Throw"],
            "pains": {"hunger": {"rate": 0.05, "threshold": 0.2}},
            "rules": [{"sensor": "Food", "motor": "Eat", "relieves": "hunger"}],
        }
    )


def eat_report(seeds: int, overrides: dict[str, Any]) -> None:
    sc = eat_when_hungry()
    rules = World(sc).rules
    for label, agent in (
        ("falcon", "falcon"),
        ("q", "q"),
        ("random", "random"),
        ("oracle", "oracle"),
    ):
        tails = []
        for seed in range(1, seeds + 1):
            if agent == "falcon" and overrides:
                agent_obj = make_agent("falcon", params=FalconParams(**overrides), rules=rules)
                tails.append(run(sc, agent_obj, seed=seed).record["tail_pain"])
            else:
                tails.append(run(sc, agent, seed=seed).record["tail_pain"])
        print(
            f"  {label:7s} " + " ".join(f"{t:.4f}" for t in tails) + f"  mean {np.mean(tails):.4f}"
        )


def parse_set(items: list[str]) -> dict[str, Any]:
    """``KEY=VALUE`` overrides of TD-FALCON's parameters (the commands' ``--set`` parser)."""
    out = parse_overrides(items, ["falcon"])["falcon"]
    FalconParams(**out)  # fail early on a bad key or value
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, nargs="+", default=[6, 10])
    ap.add_argument("--agents", nargs="+", default=["falcon", "ml", "q", "random", "oracle"])
    ap.add_argument("--seeds", type=int, default=5, help="seeds 1..N")
    ap.add_argument("--steps", type=int, default=None, help="default: the scenario's")
    ap.add_argument("--every", type=int, default=2000, help="curve sampling step")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--json", help="also write all rows to this file")
    ap.add_argument("--eat", action="store_true", help="only the one-level eat-when-hungry world")
    args = ap.parse_args()
    overrides = parse_set(args.set)
    if args.eat:
        print(f"eat-when-hungry, 3000 steps, tail pain, seeds 1-{args.seeds} {overrides or ''}")
        eat_report(args.seeds, overrides)
        return
    agents = [a for a in args.agents if a in AGENTS]
    skipped = sorted(set(args.agents) - set(agents))
    if skipped:
        print(f"not registered, skipped: {', '.join(skipped)}")
    jobs = [
        (lv, a, s, overrides, args.steps, args.every)
        for lv in args.levels
        for a in agents
        for s in range(1, args.seeds + 1)
    ]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        rows = list(pool.map(one, jobs))
    if overrides:
        print(f"falcon overrides: {overrides}")
    for lv in args.levels:
        mine = [r for r in rows if r["levels"] == lv]
        tails_of = {a: [r["tail_pain"] for r in mine if r["agent"] == a] for a in agents}
        mean = {a: float(np.mean(t)) for a, t in tails_of.items()}
        print(f"\npaper-{lv} graded, seeds 1-{args.seeds}: tail pain per seed, mean, steps/s")
        for a in agents:
            rs = [r for r in mine if r["agent"] == a]
            tails = " ".join(f"{r['tail_pain']:.4f}" for r in rs)
            sps = np.mean([r["steps_per_second"] for r in rs])
            cats = f"  categories {[r['categories'] for r in rs]}" if a == "falcon" else ""
            print(f"  {a:7s} {tails}  mean {mean[a]:.4f}  {sps:,.0f}/s{cats}")
        if "falcon" in mean:
            for other in ("ml", "oracle", "random", "q"):
                if other in mean and mean[other] > 0:
                    print(f"  falcon/{other} = {mean['falcon'] / mean[other]:.2f}")
        print(f"  moving average of P_p (W=200), mean over seeds, every {args.every} steps:")
        for a in agents:
            curve = np.mean([r["curve"] for r in mine if r["agent"] == a], axis=0)
            print(f"  {a:7s} " + " ".join(f"{v:.3f}" for v in curve))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f)


if __name__ == "__main__":
    main()
