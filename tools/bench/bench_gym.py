"""Speed of the Gymnasium env and of the deep RL agents: ``python tools/bench/bench.py --deep``.

- ``world``: a random policy stepping :class:`cogarch.world.World` directly (draw a visible pair,
  step), the bare simulator;
- ``env``: the same policy through :class:`cogarch.gym.CogarchEnv` (``action_masks``, ``step``,
  the float32 observation and info dict); ``gym.make``: the same through ``gymnasium.make``'s
  wrappers (order enforcing, passive env checker);
- ``dqn``, ``ppo``: steps/s of the runner loop with the deep agents, defaults, whole run
  (their training updates included), from a fresh network.

Each figure is steps over wall seconds of one timed loop after an untimed warm-up; the env rows
are the median of ``repeats`` loops.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from cogarch.world.seeding import world_and_agent_rngs
from cogarch.run.loop import run
from cogarch.scenario.builtin import chain_scenario
from cogarch.world import World


def world_loop(levels: int, mode: str, steps: int, seed: int) -> float:
    """Steps/s of a random policy on the bare world."""
    world = World(chain_scenario(levels), mode=mode)  # type: ignore[arg-type]
    world_rng, rng = world_and_agent_rngs(seed)
    obs = world.reset(rng=world_rng)
    start = time.perf_counter()
    for _ in range(steps):
        actions = obs.visible.actions
        obs = world.step(actions[int(rng.integers(len(actions)))])
    return steps / (time.perf_counter() - start)


def env_loop(levels: int, mode: str, steps: int, seed: int, *, make: bool) -> float:
    """Steps/s of the same policy through the Gymnasium env (raw, or via ``gymnasium.make``)."""
    import gymnasium as gym

    from cogarch.gym import CogarchEnv, env_id

    env: Any = (gym.make(env_id(f"paper-{levels}", mode)) if make
                else CogarchEnv(chain_scenario(levels), mode=mode))  # type: ignore[arg-type]
    _, rng = world_and_agent_rngs(seed)
    env.reset(seed=seed)
    masks = env.unwrapped.action_masks
    start = time.perf_counter()
    for _ in range(steps):
        visible = np.flatnonzero(masks())
        env.step(visible[int(rng.integers(len(visible)))])
    return steps / (time.perf_counter() - start)


def deep_rate(name: str, levels: int, steps: int, seed: int) -> dict[str, Any]:
    """Steps/s of one whole run of a deep agent (defaults) through the runner."""
    record = run(chain_scenario(levels), name, steps=steps, seed=seed).record
    return {"steps": steps, "steps_per_second": record["steps_per_second"],
            "elapsed_seconds": record["elapsed_seconds"], "tail_pain": record["tail_pain"]}


def versions() -> dict[str, str | None]:
    """Versions of the libraries these rows run (None where not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    out: dict[str, str | None] = {}
    for name in ("gymnasium", "torch", "stable-baselines3", "sb3-contrib"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


def measure(*, levels: tuple[int, ...], env_steps: int, deep_steps: int, repeats: int,
            seed: int = 1, mode: str = "graded") -> dict[str, Any]:
    """Every row, at every level count; deep agents missing their extra get a null and why."""
    out: dict[str, Any] = {"mode": mode, "env_steps": env_steps, "deep_steps": deep_steps,
                           "repeats": repeats, "versions": versions(), "levels": {}}
    for n in levels:
        row: dict[str, Any] = {}
        loops: dict[str, tuple[Callable[..., float], dict[str, Any]]] = {
            "world": (world_loop, {}),
            "env": (env_loop, {"make": False}),
            "gym.make": (env_loop, {"make": True}),
        }
        for key, (fn, kw) in loops.items():
            fn(n, mode, env_steps, seed, **kw)  # warm-up (imports, caches)
            rates = [fn(n, mode, env_steps, seed, **kw) for _ in range(repeats)]
            row[key] = round(statistics.median(rates), 1)
        row["env_vs_world"] = round(row["env"] / row["world"], 3)
        for name in ("dqn", "ppo"):
            try:
                run(chain_scenario(n), name, steps=50, seed=seed)  # warm-up: torch imports
                row[name] = deep_rate(name, n, deep_steps, seed)
            except Exception as exc:  # a missing extra, reported, not fatal
                row[name] = {"steps_per_second": None, "error": str(exc)}
        out["levels"][str(n)] = row
    return out


def table(result: dict[str, Any]) -> str:
    """The markdown table of docs/performance.md."""
    lines = ["| levels | world | env | gym.make | env / world | dqn | ppo |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    for n, row in result["levels"].items():
        cells = [f"{row[k]:,.0f}" for k in ("world", "env", "gym.make")]
        cells.append(f"{row['env_vs_world']:.2f}")
        for name in ("dqn", "ppo"):
            v = row[name]["steps_per_second"]
            cells.append("n/a" if v is None else f"{v:,.0f}")
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
