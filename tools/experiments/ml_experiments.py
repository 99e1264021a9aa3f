"""The ML agent's numbers for docs/ml-agent.md, printed as markdown tables.

    python tools/experiments/ml_experiments.py fig2 [--seeds 1-5] [--jobs 2]  # criteria + Fig. 2
    python tools/experiments/ml_experiments.py fig2 --set preset=extended     # extended preset
    python tools/experiments/ml_experiments.py scenarios [--seeds 1-5]        # non-chain worlds
    python tools/experiments/ml_experiments.py speed [--repeats 3]            # steps/s, paper-18
    python tools/experiments/ml_experiments.py fig2 --set boredom_passes=0    # any MLParams key

``fig2`` runs the ML agent, the oracle and the random agent on ``chain_scenario(n, mode=m)`` at
6, 10, 14 and 18 levels in graded and normal mode, each run a :class:`~cogarch.run.spec.RunSpec`
executed on the library's backend (``--jobs 1``: in this process; more: a spawned process pool,
as ``cogarch sweep`` runs). ``speed`` times the agent
loop (act, world step, learn, the runner's bookkeeping) on paper-18 after learning: the steps
from 25,000 to 50,000 of a 50,000-step run, through the runner's progress callback.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from cogarch.agents import parameter_models
from cogarch.agents.ml import MLParams
from cogarch.experiments.backends import make_backend
from cogarch.run.callbacks import ProgressCallback
from cogarch.paper.published import FIG2_LEARNED_ALL
from cogarch.run.record import Record
from cogarch.run.loop import run
from cogarch.run.overrides import parse_overrides
from cogarch.run.spec import RunSpec
from cogarch.scenario import load_scenario
from cogarch.scenario.builtin import PAPER_LEVELS, chain_scenario, level_names
from cogarch.scenario.model import MODES, check_seed

ROOT = Path(__file__).resolve().parents[2]
#: Fig. 2 of the paper gives numbers in the text only for six levels.
OWN_SCENARIOS = ("household", "two-pains")


def _seeds(text: str) -> list[int]:
    """``1-5`` (inclusive) or ``3``: each seed checked against the scenario model's bound."""
    lo, _, hi = text.partition("-")
    return [check_seed(s) for s in range(int(lo), int(hi or lo) + 1)]


#: One row of a table: (scenario kind, chain size, mode, seed, ML parameter overrides).
Job = tuple[str, int, str, int, dict[str, Any]]
#: The agents run for every row (``--set`` applies to ML only).
ROW_AGENTS = ("ml", "oracle", "random")


def _specs(job: Job) -> dict[str, RunSpec]:
    """The row's runs, one spec per agent of :data:`ROW_AGENTS`."""
    kind, size, mode, seed, overrides = job
    sc = chain_scenario(size, mode=mode) if kind == "chain" else load_scenario(
        ROOT / "scenarios" / f"{kind}.yaml", agent_models=parameter_models)
    return {
        agent: RunSpec.build(
            sc, agent=agent, mode=mode, seed=seed, overrides=overrides if agent == "ml" else None
        )
        for agent in ROW_AGENTS
    }


def _run_all(jobs: Sequence[Job], workers: int) -> list[dict[str, Any]]:
    """Every job's rows, in job order, its runs executed on the library's local backend."""
    specs = [_specs(j) for j in jobs]
    records: dict[str, Record] = {}
    with make_backend("local", workers=max(1, workers)) as backend:
        for task, record in backend.map_unordered(s for row in specs for s in row.values()):
            records[task.run_id] = record
    return [
        {"kind": kind, "size": size, "mode": mode, "seed": seed,
         **{agent: records[spec.run_id] for agent, spec in row.items()}}
        for (kind, size, mode, seed, _), row in zip(jobs, specs, strict=True)
    ]


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):,.0f}" if values else "-"


def _criteria_rows(results: list[dict[str, Any]], label: str) -> list[str]:
    rows = []
    for r in results:
        ml, oracle = r["ml"], r["oracle"]
        bound = 1.5 * oracle["tail_pain"] + 0.02
        ok = ml["learned_all_at"] is not None and ml["tail_pain"] <= bound
        la = ml["learned_all_at"]
        rows.append(
            f"| {label.format(**r)} | {r['mode']} | {r['seed']} | "
            f"{'null' if la is None else f'{la:,}'} | {ml['tail_pain']:.4f} | "
            f"{oracle['tail_pain']:.4f} | {bound:.4f} | {r['random']['tail_pain']:.3f} | "
            f"{'yes' if ok else 'NO'} |"
        )
    return rows


_CRITERIA_HEAD = [
    "| scenario | mode | seed | ML learned_all_at | ML tail pain | oracle tail pain | "
    "bound 1.5 x oracle + 0.02 | random tail pain | met |",
    "|---|---|---:|---:|---:|---:|---:|---:|---|",
]


def fig2(seeds: list[int], workers: int, overrides: dict[str, Any]) -> None:
    jobs = [("chain", n, m, s, overrides)
            for n in PAPER_LEVELS for m in ("graded", "normal") for s in seeds]
    results = _run_all(jobs, workers)
    by = {(r["size"], r["mode"]): [] for r in results}  # type: dict[tuple[int, str], list]
    for r in results:
        by[(r["size"], r["mode"])].append(r)
    met = sum(1 for r in results if r["ml"]["learned_all_at"] is not None
              and r["ml"]["tail_pain"] <= 1.5 * r["oracle"]["tail_pain"] + 0.02)
    print(f"### Fig. 2: median learned_all_at (seeds {seeds[0]}-{seeds[-1]})\n")
    print("| levels | graded | normal | graded / normal (both from step 0) | last stage at "
          "| paper graded | paper normal |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in PAPER_LEVELS:
        g = [r["ml"]["learned_all_at"] for r in by[(n, "graded")]]
        nm = [r["ml"]["learned_all_at"] for r in by[(n, "normal")]]
        last = (len(level_names(n)) - 2) * 500
        gs, ns = [x for x in g if x is not None], [x for x in nm if x is not None]
        ratio = f"{statistics.median(gs) / statistics.median(ns):.3g}" if gs and ns else "-"
        said = FIG2_LEARNED_ALL.get(n, {})
        paper = (said.get("graded", "not in the text"), said.get("normal", "not in the text"))
        print(f"| {n} | {_median(gs)} | {_median(ns)} | {ratio} | {last:,} | "
              f"{paper[0]} | {paper[1]} |")
    print(f"\n### Criteria per run: {met} of {len(results)} runs met both\n")
    print("\n".join(_CRITERIA_HEAD + _criteria_rows(results, "paper-{size}")))


def scenarios(seeds: list[int], workers: int, overrides: dict[str, Any]) -> None:
    jobs = [(k, 0, m, s, overrides)
            for k in OWN_SCENARIOS for m in MODES for s in seeds]
    results = _run_all(jobs, workers)
    print(f"### Non-chain scenarios (seeds {seeds[0]}-{seeds[-1]})\n")
    print("\n".join(_CRITERIA_HEAD + _criteria_rows(results, "{kind}")))


def speed(repeats: int, overrides: dict[str, Any]) -> None:
    print("### Speed on paper-18 (steps/s of the agent loop, one process)\n")
    print("Wall clock, and per CPU second of this process (the machine may be shared).\n")
    print("| agent | mode | steps 25k-50k, wall | steps 25k-50k, CPU | steps 40k-50k, CPU "
          "| whole run, wall (runner) |")
    print("|---|---|---:|---:|---:|---:|")
    for agent in ("ml", "random"):
        for mode in MODES:
            wall, cpu, tail, whole = [], [], [], []
            for _ in range(repeats):
                marks: dict[int, tuple[float, float]] = {}

                def mark(done: int, total: int, marks: dict = marks) -> None:
                    marks[done] = (time.perf_counter(), time.process_time())

                rec = run(chain_scenario(18, mode=mode, steps=50_000), agent, seed=1,
                          callbacks=[ProgressCallback(mark)],
                          overrides=overrides if agent == "ml" else None).record
                wall.append(25_000 / (marks[50_000][0] - marks[25_000][0]))
                cpu.append(25_000 / (marks[50_000][1] - marks[25_000][1]))
                tail.append(10_000 / (marks[50_000][1] - marks[40_000][1]))
                whole.append(rec["steps_per_second"])
            name = "ml" if agent == "ml" else "random (the world and loop alone)"
            print(f"| {name} | {mode} | {statistics.median(wall):,.0f} | "
                  f"{statistics.median(cpu):,.0f} | {statistics.median(tail):,.0f} | "
                  f"{statistics.median(whole):,.0f} |")
    long_steps, window = 200_000, 50_000
    cpu_at: dict[int, float] = {}
    run(chain_scenario(18, mode="normal", steps=long_steps), "ml", seed=1, overrides=overrides,
        callbacks=[ProgressCallback(
            lambda done, total: cpu_at.__setitem__(done, time.process_time())
        )])
    print(f"\nOne {long_steps:,}-step ML run on paper-18 (normal), steps per CPU second by "
          f"window:\n")
    print("| steps | " + " | ".join(f"{a // 1000}k-{(a + window) // 1000}k"
                                    for a in range(window, long_steps, window)) + " |")
    print("|---|" + "---:|" * (long_steps // window - 1))
    print("| ml | " + " | ".join(f"{window / (cpu_at[a + window] - cpu_at[a]):,.0f}"
                                  for a in range(window, long_steps, window)) + " |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=["fig2", "scenarios", "speed"])
    ap.add_argument("--seeds", default="1-5", help="inclusive range, e.g. 1-5")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (at most 2 here)")
    ap.add_argument("--repeats", type=int, default=3, help="speed: runs per row")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="override an ML parameter (validated by MLParams)")
    args = ap.parse_args(argv)
    overrides = parse_overrides(args.set, ["ml"])["ml"]
    MLParams.model_validate(overrides)  # fail early on a bad key or value
    if overrides:
        print(f"ML parameter overrides: {overrides}\n")
    if args.what == "fig2":
        fig2(_seeds(args.seeds), args.jobs, overrides)
    elif args.what == "scenarios":
        scenarios(_seeds(args.seeds), args.jobs, overrides)
    else:
        speed(args.repeats, overrides)
    return 0


if __name__ == "__main__":
    sys.exit(main())
