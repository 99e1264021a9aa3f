"""The Crafter adapter's cost over Crafter's own step, measured in one run.

One ``cogarch run crafter`` (agent ``random`` on the macros by default) with Crafter's
``Env.step`` and ``Env.reset`` timed from outside: the adapter's overhead is the run's time
outside both (choosing, macros, path search, view, observations, learning) over the time inside
``Env.step``. Crafter's own step cost with its image (what the scoreboard's pixel agents pay) is
measured beside it on random primitive actions, resets excluded. Prints one JSON object.

    python tools/bench/crafter_speed.py --steps 20000 --seed 1 [--agent random] [--options area=64]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from typing import Any

import numpy as np


def _timed(cls: type, name: str, box: dict[str, float]) -> None:
    original = getattr(cls, name)

    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return original(self, *args, **kwargs)
        finally:
            box[name] += time.perf_counter() - start

    setattr(cls, name, wrapper)


def adapter_run(*, agent: str, steps: int, seed: int, options: str) -> dict[str, Any]:
    """One run with Crafter's step and reset timed; the adapter's share of the rest."""
    from cogarch.run.loop import run
    from cogarch.scenario.builtin import resolve_scenario
    from cogarch.world import crafter as adapter

    box = {"step": 0.0, "reset": 0.0}
    _timed(adapter.SymbolicEnv, "step", box)
    _timed(adapter.SymbolicEnv, "reset", box)
    sc = resolve_scenario("crafter" + (f":{options}" if options else ""))
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = run(sc, agent, steps=steps, seed=seed)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    outside = wall - box["step"] - box["reset"]
    return {
        "scenario": sc.name, "agent": agent, "steps": steps, "seed": seed,
        "wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2),
        "crafter_step_seconds": round(box["step"], 2),
        "crafter_reset_seconds": round(box["reset"], 2),
        "adapter_seconds": round(outside, 2),
        "episodes": result.record["world"]["episodes"],
        "crafter_step_us": round(1e6 * box["step"] / steps, 1),
        "adapter_us_per_step": round(1e6 * outside / steps, 1),
        "adapter_overhead": round(outside / box["step"], 3),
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
        start = time.perf_counter()
        _, _, done, _ = env.step(action)
        inside += time.perf_counter() - start
        if done:
            env.reset()
    return {"render": render, "steps": steps, "step_us": round(1e6 * inside / steps, 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--agent", default="random")
    parser.add_argument("--options", default="")
    args = parser.parse_args()
    out = {
        "load": os.getloadavg(),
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
