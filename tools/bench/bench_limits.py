"""Benchmark cogarch at the README's limits: time and peak memory, each case in its own process.

    python tools/bench/bench_limits.py                       # all cases, 1,000 levels, 10,000 steps
    python tools/bench/bench_limits.py --cases load,world,show --levels 1000
    python tools/bench/bench_limits.py --cases run --agents ml,oracle --steps 10000 --timeout 600
    python tools/bench/bench_limits.py --cases run --agents dqn --modes graded --timeout 0

Cases: ``load`` (parse the N-level chain), ``world`` (World() in both modes), ``run`` (each agent
for ``--steps`` steps in each of ``--modes``), ``show`` (graph show on diamond graphs and on
chains of growing size: lines and seconds must grow linearly). Peak memory is the child's max
RSS from ``wait4``; a case past ``--timeout`` seconds (0: no limit) is killed and reported as
such. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

LOAD = """
from cogarch.scenario import load_scenario
load_scenario({path!r})
"""
WORLD = """
import numpy as np
from cogarch.scenario import load_scenario
from cogarch.world import World
w = World(load_scenario({path!r}), mode={mode!r})
w.reset(rng=np.random.default_rng(0))
"""
SHOW = """
import time
from rich.console import Console
from cogarch.cli.graph_cmd import graph_tree
import networkx as nx
from cogarch.concepts.evaluation import truth_graph
from cogarch.concepts import add_edge, add_node
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World
def diamonds(levels):  # the graph of tests/test_graph_show_scaling.py: 2**levels paths
    g = nx.DiGraph(format="cogarch-concepts", version=1, scenario="diamonds")
    add_node(g, "pain:hunger")
    add_edge(g, "goal:Eat@Food", "pain:hunger", "relieves", weight=1.0)
    add_edge(g, "goal:Eat@Food", "resource:r0", "consumes", weight=1.0)
    for i in range(levels):
        for side in ("A", "B"):
            goal = "goal:M" + side + str(i) + "@S" + str(i)
            add_edge(g, goal, "resource:r" + str(i), "restores", weight=1.0)
            add_edge(g, goal, "resource:r" + str(i + 1), "consumes", weight=1.0)
    return g
g = diamonds({n}) if {kind!r} == "diamond" else truth_graph(World(chain_scenario({n})).rules)
console = Console(width=200, record=True, file=open(__import__("os").devnull, "w"))
start = time.perf_counter()
tree, _ = graph_tree(g, title="g")
console.print(tree)
print(len(console.export_text().splitlines()), round(time.perf_counter() - start, 3))
"""


def measure(argv: list[str], timeout: float) -> tuple[str, float, int, str]:
    """(status, seconds, peak RSS in MB, stdout) of one child process."""
    start = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    deadline = start + timeout if timeout > 0 else float("inf")
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() > deadline:
            proc.send_signal(signal.SIGKILL)
            pid, status, usage = os.wait4(proc.pid, 0)
            return "timeout", time.perf_counter() - start, usage.ru_maxrss // 1024, ""
        time.sleep(0.05)
    out = proc.stdout.read().decode() if proc.stdout else ""
    err = proc.stderr.read().decode() if proc.stderr else ""
    code = os.waitstatus_to_exitcode(status)
    last = err.strip().splitlines()[-1][:80] if err.strip() else ""
    state = "ok" if code == 0 else f"exit {code}: {last}"
    return state, time.perf_counter() - start, usage.ru_maxrss // 1024, out.strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--cases", default="load,world,run,show")
    ap.add_argument("--levels", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=10_000)
    ap.add_argument("--agents", default="random,oracle,ml,q,dyna,falcon,dqn,ppo")
    ap.add_argument("--modes", default="normal,graded", help="modes of the run case")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per case; 0: none")
    args = ap.parse_args()
    cases = args.cases.split(",")
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / f"chain-{args.levels}.yaml")
        subprocess.run(
            [py, str(ROOT / "tools" / "regen" / "make_scenarios.py"), "--levels", str(args.levels),
             "--out", path],
            check=True, stdout=subprocess.DEVNULL,
        )
        print(f"levels {args.levels}, steps {args.steps}\n")
        print("| case | status | seconds | peak MB | output |")
        print("|---|---|---:|---:|---|")

        def row(name: str, argv: list[str]) -> None:
            state, secs, mb, out = measure(argv, args.timeout)
            print(f"| {name} | {state} | {secs:.1f} | {mb} | {out} |", flush=True)

        if "load" in cases:
            row("load scenario", [py, "-c", LOAD.format(path=path)])
        if "world" in cases:
            for mode in ("normal", "graded"):
                row(f"World() {mode}", [py, "-c", WORLD.format(path=path, mode=mode)])
        if "run" in cases:
            for agent in args.agents.split(","):
                for mode in args.modes.split(","):
                    row(
                        f"run {agent} {mode}",
                        [py, "-m", "cogarch", "run", path, "--agent", agent, "--mode", mode,
                         "--steps", str(args.steps), "--quiet"],
                    )
        if "show" in cases:
            for kind, sizes in (("diamond", (33, 66, 132)), ("chain", (250, 500, 1000))):
                for n in sizes:
                    row(f"graph show {kind} {n} (lines, s)",
                        [py, "-c", SHOW.format(n=n, kind=kind)])


if __name__ == "__main__":
    main()
