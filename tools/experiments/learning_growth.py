"""How the ML agent's learning time grows with chain size (docs/performance.md, Learning growth).

    python tools/experiments/learning_growth.py run --out growth.jsonl \
        [--levels 6,18,50,100,200,500,1000] [--modes graded,normal]
        [--agents ml,ml@extended,ml@extended+explore=context] [--seed 1] [--cap 600]
        [--steps 100000000]
    python tools/experiments/learning_growth.py report growth.jsonl \
        [--figure docs/figures/learning-growth.png]

``run`` runs every (agent, mode, levels) once, each in its own process at ``nice -n 5``, on
``chain_scenario(levels, mode=mode, steps=STEPS)``, and stops it at ``learned_all_at`` (the
library's :class:`~cogarch.run.callbacks.StopWhenLearned`) or once its process has used
``--cap`` CPU seconds (``CpuCap``; CPU, so that the load of a shared machine does not move
the cap), whichever comes first. Each line of the output is one
run: ``learned_all_at`` (null when not learned within the cap), ``steps_run``, the wall and CPU
seconds of the whole process (the world's and agent's build included), its peak resident
memory, how many of the rule edges the graph held at the end, the load average before and after.
An agent ``NAME@PRESET+key=value+...`` passes the ``key=value`` overrides (``--set``). A size
whose smaller size was not learned within the cap is skipped for that agent and mode (it would
not be either). Lines already in ``--out`` are kept and not run again (a resumed measurement).

``report`` prints the markdown table and the fitted log-log slopes (least squares of
log learned_all_at on log levels over the sizes learned, per agent and mode), and draws the
figure (matplotlib, Agg).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[2]
LEVELS = (6, 18, 50, 100, 200, 500, 1000)
MODES = ("graded", "normal")
AGENTS = ("ml", "ml@extended", "ml@extended+explore=context")


def _agent(label: str) -> tuple[str, dict[str, Any]]:
    """``ml@extended+explore=context`` -> (``ml@extended``, {``explore``: ``context``})."""
    name, *sets = label.split("+")
    overrides = {}
    for item in sets:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"learning_growth: bad override {item!r} in agent {label!r}")
        overrides[key] = yaml.safe_load(value)  # as --set reads a value
    return name, overrides


def one(
    *, levels: int, mode: str, agent: str, seed: int, cap: float, steps: int
) -> dict[str, Any]:
    """One run in this process, stopped when learned or after ``cap`` CPU seconds."""
    from cogarch.concepts.evaluation import coverage
    from cogarch.run.callbacks import Callback, RunState, StopWhenLearned
    from cogarch.run.loop import run
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world import World

    class CpuCap(Callback):
        """Stops the run once this process has used ``cap`` CPU seconds (checked every 1,000
        steps): CPU, not wall, so that a shared machine's load does not move the cap."""

        name = "cpu-cap"

        def on_step(self, run: RunState) -> bool:
            return run.t % 1000 != 0 or time.process_time() < cap

    started = time.perf_counter()
    name, sets = _agent(agent)
    scenario = chain_scenario(levels, mode=mode, steps=steps)
    result = run(
        scenario, name, seed=seed, overrides=sets or None,
        callbacks=[StopWhenLearned(), CpuCap()],
    )
    record = result.record
    graph = result.graph
    rules = World(scenario).rules
    cov = coverage(graph, rules) if graph is not None else None
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return {
        "agent": agent, "mode": mode, "levels": levels, "seed": seed,
        "learned_all_at": record["learned_all_at"],
        "steps_run": record.get("steps_run", record["steps"]),
        "stopped_by": record.get("stopped_by"),
        "loop_seconds": record["elapsed_seconds"],
        "wall_seconds": round(time.perf_counter() - started, 2),
        "cpu_seconds": round(usage.ru_utime + usage.ru_stime, 2),
        "peak_rss_mb": round(usage.ru_maxrss / 1024, 1),  # Linux: kilobytes
        "rules_learned": None if cov is None else sum(r.status == "learned" for r in cov.rules),
        "rules": len(rules.rules),
        "cpu_cap": cap,
    }


def _commit() -> str:
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                         capture_output=True, text=True, check=False)
    return out.stdout.strip() or "unknown"


def run_all(args: argparse.Namespace) -> None:
    out = Path(args.out)
    done: dict[tuple[str, str, int], dict[str, Any]] = {}
    if out.exists():
        for line in out.read_text().splitlines():
            row = json.loads(line)
            done[row["agent"], row["mode"], row["levels"]] = row
    commit = _commit()
    for agent in args.agents.split(","):
        for mode in args.modes.split(","):
            failed = False
            for levels in (int(x) for x in args.levels.split(",")):
                key = (agent, mode, levels)
                if key in done:
                    failed = failed or done[key]["learned_all_at"] is None
                    continue
                if failed:
                    print(f"skip {agent} {mode} {levels}: a smaller size was not learned",
                          file=sys.stderr)
                    continue
                load = os.getloadavg()[0]
                cmd = ["nice", "-n", "5", sys.executable, __file__, "one", "--levels", str(levels),
                       "--mode", mode, "--agent", agent, "--seed", str(args.seed),
                       "--cap", str(args.cap), "--steps", str(args.steps)]
                proc = subprocess.run(cmd, capture_output=True, text=True, check=False,
                                      timeout=args.cap * 20 + 600)
                if proc.returncode != 0:
                    raise SystemExit(f"learning_growth: {' '.join(cmd)} failed:\n{proc.stderr}")
                row = json.loads(proc.stdout.strip().splitlines()[-1])
                row.update(commit=commit, load_before=round(load, 2),
                           load_after=round(os.getloadavg()[0], 2),
                           utc=time.strftime("%Y-%m-%d %H:%M", time.gmtime()))
                print(json.dumps(row), file=sys.stderr)
                with out.open("a") as fh:
                    fh.write(json.dumps(row) + "\n")
                failed = row["learned_all_at"] is None


def slopes(rows: Sequence[dict[str, Any]]) -> dict[tuple[str, str], tuple[float, int, int]]:
    """Per (agent, mode): the least-squares slope of log learned_all_at on log levels, and the
    smallest and largest size it is fitted over (sizes learned only; at least two)."""
    import numpy as np

    out: dict[tuple[str, str], tuple[float, int, int]] = {}
    groups: dict[tuple[str, str], list[tuple[int, int]]] = {}
    for r in rows:
        if r["learned_all_at"]:
            point = (r["levels"], r["learned_all_at"])
            groups.setdefault((r["agent"], r["mode"]), []).append(point)
    for key, points in groups.items():
        if len(points) >= 2:
            x = np.log([p[0] for p in points])
            y = np.log([p[1] for p in points])
            out[key] = (float(np.polyfit(x, y, 1)[0]), min(p[0] for p in points),
                        max(p[0] for p in points))
    return out


def report(args: argparse.Namespace) -> None:
    rows = [json.loads(line) for line in Path(args.file).read_text().splitlines()]
    print("| agent | mode | levels | learned_all_at | steps run | loop s | process wall s | "
          "CPU s | peak RSS MB | rules learned | load |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in sorted(rows, key=lambda r: (r["agent"], r["mode"], r["levels"])):
        learned = f"{r['learned_all_at']:,}" if r["learned_all_at"] is not None else (
            f"not within {r['cpu_cap']:.0f} CPU s")
        print(f"| `{r['agent']}` | {r['mode']} | {r['levels']:,} | {learned} | "
              f"{r['steps_run']:,} | {r['loop_seconds']:.1f} | {r['wall_seconds']:.1f} | "
              f"{r['cpu_seconds']:.1f} | {r['peak_rss_mb']:.0f} | {r['rules_learned']} of "
              f"{r['rules']} | {r['load_before']:.1f}-{r['load_after']:.1f} |")
    print()
    print("| agent | mode | log-log slope | sizes fitted |")
    print("|---|---|---:|---|")
    fitted = slopes(rows)
    for (agent, mode), (slope, lo, hi) in sorted(fitted.items()):
        print(f"| `{agent}` | {mode} | {slope:.2f} | {lo:,}-{hi:,} |")
    if args.figure:
        _figure(rows, Path(args.figure))


def _figure(rows: Sequence[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cogarch.scenario.builtin import CHAIN_DEFAULTS

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    agents = sorted({r["agent"] for r in rows})
    colour = {a: f"C{i}" for i, a in enumerate(agents)}  # one colour per agent in both panels
    sizes = sorted({r["levels"] for r in rows})
    for ax, mode in zip(axes, MODES, strict=True):
        if mode == "graded":  # no rule of a level can be seen before its stage appears
            floor = [(n, CHAIN_DEFAULTS["every"] * (n - 2)) for n in sizes if n > 2]
            ax.plot([p[0] for p in floor], [p[1] for p in floor], ls="--", color="grey",
                    label="last stage appears")
        for agent in agents:
            pts = sorted((r["levels"], r["learned_all_at"]) for r in rows
                         if r["agent"] == agent and r["mode"] == mode and r["learned_all_at"])
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=agent,
                        color=colour[agent])
            capped = [(r["levels"], r["steps_run"]) for r in rows if r["agent"] == agent
                      and r["mode"] == mode and r["learned_all_at"] is None]
            if capped:
                ax.scatter([p[0] for p in capped], [p[1] for p in capped], marker="^",
                           facecolors="none", edgecolors=colour[agent])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{mode} chains")
        ax.set_xlabel("levels")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("learned_all_at (steps)")
    axes[0].legend(fontsize=8)
    fig.suptitle("ML agent: steps until every rule is learned (open triangles: steps run "
                 "when the CPU cap stopped an unlearned run)", fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    print(f"figure: {path}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run the grid, one process per run")
    p.add_argument("--out", required=True)
    p.add_argument("--levels", default=",".join(map(str, LEVELS)))
    p.add_argument("--modes", default=",".join(MODES))
    p.add_argument("--agents", default=",".join(AGENTS))
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--cap", type=float, default=600.0, help="CPU seconds per run")
    p.add_argument("--steps", type=int, default=100_000_000, help="step budget per run")
    o = sub.add_parser("one", help="one run in this process (what run starts)")
    o.add_argument("--levels", type=int, required=True)
    o.add_argument("--mode", required=True)
    o.add_argument("--agent", required=True)
    o.add_argument("--seed", type=int, default=1)
    o.add_argument("--cap", type=float, default=600.0)
    o.add_argument("--steps", type=int, default=100_000_000)
    r = sub.add_parser("report", help="tables, slopes and the figure from a run's file")
    r.add_argument("file")
    r.add_argument("--figure")
    args = parser.parse_args(argv)
    if args.command == "run":
        run_all(args)
    elif args.command == "one":
        print(json.dumps(one(levels=args.levels, mode=args.mode, agent=args.agent,
                             seed=args.seed, cap=args.cap, steps=args.steps)))
    else:
        report(args)


if __name__ == "__main__":
    main()
