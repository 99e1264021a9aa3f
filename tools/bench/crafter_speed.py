"""The Crafter adapter's cost over Crafter's own step, both measured in one run.

One ``cogarch run crafter`` (agent ``random`` on the macros by default) with Crafter's
``Env.step`` and ``Env.reset`` and the adapter's ``CrafterWorld.step`` and ``reset`` timed from
outside, in CPU time of the thread (``time.thread_time``, so other work on a loaded machine does
not land in either figure) and in wall time. Per primitive step:

- ``crafter_step_us``: inside Crafter's ``Env.step`` (without its image, as the adapter calls it);
- ``adapter_us``: inside the adapter's ``step`` and ``reset`` less Crafter's step and reset in
  them (macros, path search, the view, observations, episode bookkeeping);
- ``agent_loop_us``: the rest of the run (the agent's choice and learning, the run loop);
- ``adapter_overhead`` = adapter_us / crafter_step_us (issue 29's target: at most 0.20), and
  ``with_agent_overhead`` = (adapter_us + agent_loop_us) / crafter_step_us.

World generation (``Env.reset``) is reported apart, per episode. Crafter's own step with its
image (what the scoreboard's pixel agents pay) is measured beside it on random primitive
actions, resets excluded. With ``--compare-tree DIR`` the same measurement runs in fresh
processes alternately on this tree and on DIR (another checkout: before and after a change),
``--repeat`` rounds, each reported with the load average at its start, then the medians.
Prints one JSON object.

    python tools/bench/crafter_speed.py --steps 10000 --seed 1 [--agent ml] [--options area=64]
    python tools/bench/crafter_speed.py --steps 5000 --compare-tree ../before --repeat 3
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parents[2]


def _timed(cls: type, name: str, box: dict[str, float], key: str) -> None:
    """Wrap ``cls.name``: its thread CPU and wall time add to box[key], box[key + '_wall']."""
    original: Callable[..., Any] = getattr(cls, name)
    box[key] = box[key + "_wall"] = 0.0

    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        cpu, wall = time.thread_time(), time.perf_counter()
        try:
            return original(self, *args, **kwargs)
        finally:
            box[key] += time.thread_time() - cpu
            box[key + "_wall"] += time.perf_counter() - wall

    setattr(cls, name, wrapper)


def adapter_run(*, agent: str, steps: int, seed: int, options: str) -> dict[str, Any]:
    """One run with Crafter's and the adapter's step and reset timed; the shares of each."""
    from cogarch.run.loop import run
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.world import crafter as adapter

    box: dict[str, float] = {}
    _timed(adapter.SymbolicEnv, "step", box, "env_step")
    _timed(adapter.SymbolicEnv, "reset", box, "env_reset")
    _timed(adapter.CrafterWorld, "step", box, "world_step")
    _timed(adapter.CrafterWorld, "reset", box, "world_reset")
    sc = resolve_scenario("crafter" + (f":{options}" if options else ""))
    cpu0, wall0 = time.thread_time(), time.perf_counter()
    result = run(sc, agent, steps=steps, seed=seed)
    cpu, wall = time.thread_time() - cpu0, time.perf_counter() - wall0
    world = box["world_step"] + box["world_reset"]
    crafter = box["env_step"] + box["env_reset"]
    adapter_s, rest = world - crafter, cpu - world
    episodes = result.record["world"]["episodes"]

    def us(seconds: float) -> float:
        return round(1e6 * seconds / steps, 1)

    return {
        "scenario": sc.name, "agent": agent, "steps": steps, "seed": seed,
        "load": [round(v, 2) for v in os.getloadavg()],
        "wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2),
        "crafter_step_us": us(box["env_step"]),
        "adapter_us": us(adapter_s),
        "agent_loop_us": us(rest),
        "adapter_overhead": round(adapter_s / box["env_step"], 3),
        "with_agent_overhead": round((adapter_s + rest) / box["env_step"], 3),
        "episodes_finished": episodes,
        "reset_ms_per_episode": round(1e3 * box["env_reset"] / max(1, episodes + 1), 1),
        "wall": {
            "crafter_step_us": us(box["env_step_wall"]),
            "adapter_us": us(box["world_step_wall"] + box["world_reset_wall"]
                             - box["env_step_wall"] - box["env_reset_wall"]),
        },
    }


def crafter_own(*, steps: int, seed: int, render: bool) -> dict[str, Any]:
    """Crafter's ``Env.step`` on random primitive actions (with or without its image)."""
    import crafter

    from cogarch.world.crafter import SymbolicEnv

    env = (crafter.Env if render else SymbolicEnv)(seed=seed)
    env.reset()
    rng = np.random.default_rng(seed)
    inside = 0.0
    for _ in range(steps):
        action = int(rng.integers(17))
        start = time.thread_time()
        _, _, done, _ = env.step(action)
        inside += time.thread_time() - start
        if done:
            env.reset()
    return {"render": render, "steps": steps, "step_us": round(1e6 * inside / steps, 1)}


def _in_process(tree: Path, args: argparse.Namespace) -> dict[str, Any]:
    """One measurement in a fresh process importing ``tree``'s cogarch."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--steps", str(args.steps),
           "--seed", str(args.seed), "--agent", args.agent, "--options", args.options,
           "--run-only"]
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    return dict(json.loads(out))


def compare(args: argparse.Namespace) -> dict[str, Any]:
    """This tree and ``--compare-tree`` measured alternately, ``--repeat`` rounds."""
    trees = {"this": HERE, "other": Path(args.compare_tree).resolve()}
    rounds: list[dict[str, Any]] = []
    for i in range(args.repeat):
        order = ("other", "this") if i % 2 == 0 else ("this", "other")
        rounds.append({label: _in_process(trees[label], args) for label in order})
    keys = ("crafter_step_us", "adapter_us", "agent_loop_us", "adapter_overhead",
            "with_agent_overhead")
    return {
        "trees": {label: str(path) for label, path in trees.items()},
        "rounds": rounds,
        "median": {label: {k: statistics.median(r[label][k] for r in rounds) for k in keys}
                   for label in trees},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--agent", default="random")
    parser.add_argument("--options", default="")
    parser.add_argument("--compare-tree", default=None,
                        help="another checkout to measure alternately with this one")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--run-only", action="store_true",
                        help="only the adapter run (Crafter's own step not measured apart)")
    args = parser.parse_args()
    if args.compare_tree:
        out: dict[str, Any] = compare(args)
    elif args.run_only:
        out = adapter_run(agent=args.agent, steps=args.steps, seed=args.seed,
                          options=args.options)
    else:
        out = {
            "run": adapter_run(agent=args.agent, steps=args.steps, seed=args.seed,
                               options=args.options),
            "crafter_with_image": crafter_own(steps=min(args.steps, 5_000), seed=args.seed,
                                              render=True),
            "crafter_without_image": crafter_own(steps=min(args.steps, 5_000), seed=args.seed,
                                                 render=False),
        }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
