"""How cogarch scales with the world: every agent's speed and memory by size, and how long the
ML agent takes to learn a world as it grows. Each row runs in its own process.

    python tools/bench/bench_scale.py --json scale.json --plot growth.png     # both parts
    python tools/bench/bench_scale.py --part speed --levels 6,18,100,1000 --steps 10000
    python tools/bench/bench_scale.py --part learn --learn-levels 6,18,50,100,200 --learn-budget 300
    python tools/bench/bench.py --scale ...                    # the same, via bench.py

**speed**: for each size (chain worlds of ``--levels`` levels, normal mode unless ``--mode``)
and row, one child process runs ``--steps`` steps (the deep agents ``--deep-steps`` at sizes
above ``--deep-full-max`` levels: at 1,000 levels their output layer has 10^6 units and a full
run takes hours). Two rows are baselines, not agents:

- ``world``: the world step alone, ``World.step`` over actions drawn before the timer
  (uniformly among the visible actions, as the random agent draws them);
- ``loop``: the same actions through the run loop (:func:`cogarch.run.loop.run` with an agent
  that replays them and learns nothing): the world step plus the loop.

Every other row is an agent, ``random`` included. Each row reports steps per CPU second of the
timed part (``time.process_time``: the loop only, setup excluded; under a shared machine's load
CPU time moves far less than wall time), steps per wall second (the run record's
``steps_per_second``) and its own peak RSS (``ru_maxrss``: interpreter, scenario, world and
agent; a child importing torch carries torch's own). Each row's CPU speed is also given as a
ratio to the world step alone at the same size, and each row with the load average at its
start.

**learn**: the ML agent on chain worlds of ``--learn-levels`` levels in normal and graded mode
until it has learned every rule (``learned_all_at``, counted from step 0 as the run record
does) or ``--learn-budget`` seconds of its loop have passed; wall time is the child's, setup
included. ``--plot`` draws both against the number of levels (log-log).

Exit status: 0, 1 if a row failed (its error is in the JSON), 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
#: Table order: the two baselines (the world step alone; it plus the run loop), then the agents.
AGENTS = ("world", "loop", "random", "oracle", "ml", "falcon", "q", "dyna", "dqn", "ppo")
BASELINES = ("world", "loop")
DEEP = ("dqn", "ppo")


# -- one row, in the child ------------------------------------------------------------------------


def drawn_actions(world: Any, steps: int, seed: int) -> list[int]:
    """``steps`` actions drawn before any timer: uniform among the actions visible at each step
    (the stages follow the step count alone, so no world step is needed to know them)."""
    import numpy as np

    from cogarch.world.core import Visibility

    rng = np.random.default_rng(seed)
    stages = world.rules.stages
    out: list[int] = []
    for i, stage in enumerate(stages):
        end = stages[i + 1].at if i + 1 < len(stages) else steps
        n = min(end, steps) - max(stage.at, len(out))
        if n > 0:
            actions = np.asarray(Visibility.of(i, stage, world.rules.n_actions).actions)
            out.extend(actions[rng.integers(len(actions), size=n)].tolist())
    return out


def speed_row(agent: str, levels: int, mode: str, steps: int, seed: int) -> dict[str, Any]:
    """One row on the ``levels``-level chain: CPU and wall speed, this process's peak RSS."""
    from cogarch.agents.base import Agent
    from cogarch.run.callbacks import Callback
    from cogarch.run.loop import run
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world import World
    from cogarch.world.seeding import world_and_agent_rngs

    scenario = chain_scenario(levels, mode=mode)
    t0 = time.perf_counter()
    if agent == "world":
        world = World(scenario, mode=scenario.environment.mode)
        world.reset(rng=world_and_agent_rngs(seed)[0])
        actions, step = drawn_actions(world, steps, seed), world.step
        cpu, wall = time.process_time(), time.perf_counter()
        for a in actions:
            step(a)
        cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
        return _speed(steps, cpu, steps / wall, t0)

    class Timer(Callback):
        """CPU seconds of the run loop (setup excluded), as the record's elapsed is wall."""

        def on_start(self, run: Any) -> None:
            self.cpu = time.process_time()

        def on_end(self, run: Any) -> None:
            self.cpu = time.process_time() - self.cpu

    built: str | Agent = agent
    if agent == "loop":
        world = World(scenario, mode=scenario.environment.mode)
        built = Replay(drawn_actions(world, steps, seed))
    timer = Timer()
    result = run(scenario, built, steps=steps, seed=seed, callbacks=[timer])
    return _speed(steps, timer.cpu, result.record.get("steps_per_second"), t0)


class Replay:
    """The ``loop`` row's agent: replays actions drawn in advance and learns nothing."""

    name = "loop"

    def __init__(self, actions: list[int]) -> None:
        self._actions = actions

    def reset(self, *, knowledge: Any, rng: Any, emit: Any = None) -> None:
        self._next = iter(self._actions).__next__

    def act(self, observation: Any) -> int:
        return self._next()

    def learn(self, before: Any, action: int, after: Any) -> None:
        pass


def _speed(steps: int, cpu: float, wall_speed: float | None, t0: float) -> dict[str, Any]:
    return {
        "steps": steps,
        "cpu_seconds": cpu,
        "steps_per_cpu_second": steps / cpu if cpu > 0 else None,
        "steps_per_second": wall_speed,
        "wall_seconds": time.perf_counter() - t0,
        "peak_rss_mb": _peak_rss_mb(),
    }


def learn_row(levels: int, mode: str, budget_s: float, seed: int) -> dict[str, Any]:
    """The ML agent until it has learned everything, or ``budget_s`` seconds of its loop."""
    from dataclasses import replace

    from cogarch.agents import make_agent
    from cogarch.concepts.evaluation import LearnedAllTracker
    from cogarch.world.seeding import world_and_agent_rngs
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.scenario.model import check_mode
    from cogarch.world import World, sealed_rules

    t0 = time.perf_counter()
    scenario = chain_scenario(levels, mode=mode)
    world = World(scenario, mode=check_mode(mode))
    agent = make_agent("ml", rules=world.rules)
    world_rng, agent_rng = world_and_agent_rngs(seed)
    obs = world.reset(rng=world_rng)
    knowledge = replace(world.knowledge(), steps=scenario.steps)
    tracker = LearnedAllTracker(world.rules)
    steps, start = 0, time.perf_counter()
    with sealed_rules():  # as in the runner: the learner may not read the rules
        agent.reset(knowledge=knowledge, rng=agent_rng)
        deadline = start + budget_s
        while tracker.learned_all_at is None:
            action = agent.act(obs)
            after = world.step(action)
            agent.learn(obs, action, after)
            obs = after
            tracker.update(agent.concept_graph, agent.graph_revision, steps)  # type: ignore[attr-defined]
            steps += 1
            if steps % 1000 == 0 and time.perf_counter() > deadline:
                break
    loop = time.perf_counter() - start
    return {
        "learned_all_at": tracker.learned_all_at,
        "steps": steps,
        "loop_seconds": loop,
        "wall_seconds": time.perf_counter() - t0,
        "steps_per_second": steps / loop if loop > 0 else None,
        "peak_rss_mb": _peak_rss_mb(),
    }


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


# -- the parent -----------------------------------------------------------------------------------


def child(args: list[str], timeout: float) -> dict[str, Any]:
    """Run one row in a fresh interpreter; its JSON, or an error and the load at its start."""
    load = _load()
    cmd = [sys.executable, str(Path(__file__).resolve()), "--row", *args]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        x for x in (str(ROOT), env.get("PYTHONPATH", "")) if x
    )
    try:
        proc = subprocess.run(
            cmd, capture_output=True, text=True, timeout=timeout if timeout > 0 else None,
            env=env,
        )
    except subprocess.TimeoutExpired:
        return {"error": f"killed after {timeout:g} s", "load": load}
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        return {"error": tail, "load": load}
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["load"] = load
    return out


def _load() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def log(msg: str) -> None:
    print(f"[bench-scale {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def speed_part(args: argparse.Namespace) -> dict[str, Any]:
    rows: dict[str, dict[str, Any]] = {}
    for levels in args.levels:
        for agent in args.agents:
            steps = args.steps
            if agent in DEEP and levels > args.deep_full_max:
                steps = args.deep_steps
            log(f"speed {agent} at {levels} levels, {steps} steps")
            row = child(["speed", agent, str(levels), args.mode, str(steps), str(args.seed)],
                        args.timeout)
            rows.setdefault(str(levels), {})[agent] = row
    for by_agent in rows.values():
        world = by_agent.get("world", {})
        for row in by_agent.values():
            for key in ("steps_per_cpu_second", "peak_rss_mb"):
                base, value = world.get(key), row.get(key)
                row[f"{key}_ratio"] = value / base if base and value is not None else None
    return {"mode": args.mode, "steps": args.steps, "deep_steps": args.deep_steps,
            "deep_full_max": args.deep_full_max, "rows": rows}


def learn_part(args: argparse.Namespace) -> dict[str, Any]:
    rows: dict[str, dict[str, Any]] = {}
    for mode in args.learn_modes:
        for levels in args.learn_levels:
            log(f"learn ml {mode} at {levels} levels (budget {args.learn_budget:g} s)")
            row = child(["learn", str(levels), mode, str(args.learn_budget), str(args.seed)],
                        args.learn_budget * 2 + 120)
            rows.setdefault(mode, {})[str(levels)] = row
    return {"budget_seconds": args.learn_budget, "rows": rows}


# -- tables and the plot --------------------------------------------------------------------------


def _n(x: float | None, digits: int = 0) -> str:
    if x is None:
        return "-"
    return f"{x:,.{digits}f}"


def _load_text(load: list[float] | None) -> str:
    return "-" if not load else f"{load[0]:.1f}"


def speed_table(part: dict[str, Any]) -> str:
    rows = part["rows"]
    sizes = list(rows)
    head = "| row | " + " | ".join(
        f"{s} levels: steps/CPU s (x world step), steps/s wall, MB, load" for s in sizes
    ) + " |"
    lines = [head, "|---|" + "---:|" * len(sizes)]
    agents = [a for a in AGENTS if any(a in rows[s] for s in sizes)]
    for agent in agents:
        cells = []
        for s in sizes:
            row = rows[s].get(agent)
            if row is None:
                cells.append("-")
            elif "error" in row:
                cells.append(f"failed: {row['error']}")
            else:
                steps = "" if row["steps"] == part["steps"] else f" [{row['steps']:,} steps]"
                cells.append(
                    f"{_n(row['steps_per_cpu_second'])} "
                    f"({_n(row['steps_per_cpu_second_ratio'], 2)})"
                    f", {_n(row['steps_per_second'])}, {_n(row['peak_rss_mb'])}"
                    f", {_load_text(row['load'])}{steps}"
                )
        name = f"{agent} (baseline)" if agent in BASELINES else agent
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def learn_table(part: dict[str, Any]) -> str:
    lines = ["| levels | pairs | mode | learned_all_at | steps run | loop s | wall s | steps/s "
             "| peak MB | load |", "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for mode, by_size in part["rows"].items():
        for size, row in by_size.items():
            n = int(size)
            if "error" in row:
                lines.append(f"| {n} | {n * n:,} | {mode} | failed: {row['error']} "
                             f"| | | | | | {_load_text(row['load'])} |")
                continue
            at = row["learned_all_at"]
            learned = _n(at) if at is not None else f"not within {part['budget_seconds']:g} s"
            lines.append(
                f"| {n} | {n * n:,} | {mode} | {learned} | {_n(row['steps'])} "
                f"| {_n(row['loop_seconds'], 1)} | {_n(row['wall_seconds'], 1)} "
                f"| {_n(row['steps_per_second'])} | {_n(row['peak_rss_mb'])} "
                f"| {_load_text(row['load'])} |"
            )
    return "\n".join(lines)


def plot(part: dict[str, Any], path: Path) -> None:
    """learned_all_at and wall seconds against levels, both modes, log-log."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for mode, by_size in part["rows"].items():
        done = [(int(s), r) for s, r in by_size.items() if r.get("learned_all_at") is not None]
        if not done:
            continue
        x = [s for s, _ in done]
        ax1.plot(x, [r["learned_all_at"] for _, r in done], "o-", label=mode)
        ax2.plot(x, [r["wall_seconds"] for _, r in done], "o-", label=mode)
    for ax, title in ((ax1, "steps to learn every rule"), (ax2, "wall seconds (setup included)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("levels of the chain")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("ML agent: learning time against world size (seed 1)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


# -- command line ---------------------------------------------------------------------------------


def _ints(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a list of integers: {text!r}") from None
    if not values or any(v < 2 or v > 1000 for v in values):
        raise argparse.ArgumentTypeError(f"levels must be 2..1000: {text!r}")
    return values


def _modes(text: str) -> tuple[str, ...]:
    modes = tuple(x.strip() for x in text.split(",") if x.strip())
    if not modes or any(m not in ("normal", "graded") for m in modes):
        raise argparse.ArgumentTypeError(f"modes are normal and/or graded: {text!r}")
    return modes


def _agents(text: str) -> tuple[str, ...]:
    names = tuple(x.strip() for x in text.split(",") if x.strip())
    bad = [x for x in names if x not in AGENTS]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"unknown agent(s) {bad}; choose from {', '.join(AGENTS)}")
    return names


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1: {text!r}")
    return value


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="bench_scale.py", description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--part", choices=("speed", "learn", "both"), default="both")
    p.add_argument("--levels", type=_ints, default=(6, 18, 100, 1000))
    p.add_argument("--agents", type=_agents, default=AGENTS)
    p.add_argument("--mode", choices=("normal", "graded"), default="normal")
    p.add_argument("--steps", type=_positive, default=10_000)
    p.add_argument("--deep-steps", type=_positive, default=300,
                   help="steps of dqn and ppo above --deep-full-max levels")
    p.add_argument("--deep-full-max", type=int, default=100)
    p.add_argument("--learn-levels", type=_ints, default=(6, 18, 50, 100, 200))
    p.add_argument("--learn-modes", type=_modes, default=("normal", "graded"))
    p.add_argument("--learn-budget", type=float, default=300.0,
                   help="seconds of the ML agent's loop per learning row")
    p.add_argument("--timeout", type=float, default=900.0, help="seconds per speed row (0: none)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--plot", type=Path, default=None)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--row"]:
        return _row(argv[1:])
    args = parser().parse_args(argv)
    if args.learn_budget <= 0:
        parser().error("--learn-budget must be positive")
    for path in (args.json, args.plot):
        if path is not None and not path.resolve().parent.is_dir():
            parser().error(f"{path}: its folder does not exist")
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            parser().error("--plot needs matplotlib (pip install matplotlib)")
    started = time.time()
    result: dict[str, Any] = {
        "command": "python tools/bench/bench_scale.py " + " ".join(argv),
        "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(started)),
        "load_at_start": _load(),
        "python": platform.python_version(),
        "cpus": os.cpu_count(),
    }
    if args.part in ("speed", "both"):
        result["speed"] = speed_part(args)
        print(speed_table(result["speed"]), end="\n\n")
    if args.part in ("learn", "both"):
        result["learn"] = learn_part(args)
        print(learn_table(result["learn"]), end="\n\n")
    result["load_at_end"] = _load()
    result["seconds"] = round(time.time() - started, 1)
    if args.json is not None:
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    if args.plot is not None and "learn" in result:
        plot(result["learn"], args.plot)
    failed = [r for part in ("speed", "learn")
              for by in result.get(part, {}).get("rows", {}).values()
              for r in by.values() if "error" in r]
    return 1 if failed else 0


def _row(argv: list[str]) -> int:
    kind, *rest = argv
    if kind == "speed":
        agent, levels, mode, steps, seed = rest
        out = speed_row(agent, int(levels), mode, int(steps), int(seed))
    else:
        levels, mode, budget, seed = rest
        out = learn_row(int(levels), mode, float(budget), int(seed))
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
