"""Fig. 2 as a surface: ML's ``learned_all_at``, normal vs graded, over levels x stage interval.

The paper's Fig. 2 compares one graded schedule with the normal world. Whether graded wins
depends on how often a new level appears (``environment.every``): this experiment runs every
(levels, interval, preset) cell, normal and graded, on the same seeds, and reports the
graded/normal ratio of the median ``learned_all_at`` counted from step 0 (like for like: both
learn the whole world). A run stops as soon as the agent has learned everything (nothing after
that changes ``learned_all_at``), or at ``cap`` steps (then it counts as not learned).

Distractors are extra sensors and motors that take part in no rule (``Decoy*``, ``Fidget*``):
``d`` of each make the world ``(levels + d)^2`` pairs instead of ``levels^2``. In graded worlds
they are spread over the stages (stage j shows its own share), so the world grows in both.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.experiments.backends import Backend, Execute
from cogarch.experiments.sweep import OnResult, SweepOutcome, run_sweep
from cogarch import __version__
from cogarch.runner import Record
from cogarch.runspec import RunSpec
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Mode, Scenario

LEVELS = (6, 10, 14, 18, 30, 50)
INTERVALS = (25, 50, 100, 250, 500)
PRESETS = ("paper", "extended")
SEEDS = (1, 2, 3, 4, 5)
#: Steps after which a run that has not learned everything counts as not learned.
CAP = 150_000
MODES: tuple[Mode, ...] = ("normal", "graded")


@dataclass(frozen=True)
class SurfaceSpec:
    """One surface: its grid, seeds, the step cap and the distractor count per world."""

    levels: tuple[int, ...] = LEVELS
    intervals: tuple[int, ...] = INTERVALS
    presets: tuple[str, ...] = PRESETS
    seeds: tuple[int, ...] = SEEDS
    #: Distractor sensors (and as many motors) per real level: 1.0 doubles both.
    distractor_ratio: float = 0.0
    cap: int = CAP

    @property
    def name(self) -> str:
        return "fig2-surface" + (f"-x{self.distractor_ratio:g}" if self.distractor_ratio else "")

    def distractors(self, levels: int) -> int:
        return round(self.distractor_ratio * levels)


def distracted_chain(
    levels: int, *, every: int, distractors: int = 0, mode: Mode = "graded", steps: int = CAP
) -> Scenario:
    """The built-in ``levels``-level chain plus ``distractors`` sensors and motors doing nothing."""
    base = chain_scenario(levels, mode=mode, every=every, steps=steps)
    if distractors == 0:
        return base.model_copy(update={"name": f"chain-{levels}-e{every}"})
    data = base.model_dump(mode="json")
    decoys = [f"Decoy{i + 1}" for i in range(distractors)]
    fidgets = [f"Fidget{i + 1}" for i in range(distractors)]
    data["name"] = f"chain-{levels}-e{every}-d{distractors}"
    data["sensors"] += decoys
    data["motors"] += fidgets
    # The default chain stages made explicit (two levels at 0, one more every `every`), each
    # stage also showing its share of the distractors.
    n_stages = max(1, levels - 1)
    stages: list[dict[str, Any]] = [{"at": 0, "add": list(base.sensors[:2])}] + [
        {"at": (j - 1) * every, "add": [base.sensors[j]]} for j in range(2, levels)
    ]
    for i, (s, m) in enumerate(zip(decoys, fidgets, strict=True)):
        stages[i * n_stages // distractors]["add"] += [s, m]
    data["environment"] = {"mode": mode, "every": every, "stages": stages}
    return Scenario.model_validate(data)


def plan_surface(spec: SurfaceSpec) -> list[RunSpec]:
    """Every run of the surface. Normal worlds do not depend on the interval: one per level."""
    tasks: list[RunSpec] = []
    for n in spec.levels:
        d = spec.distractors(n)
        normal = distracted_chain(n, every=spec.intervals[0], distractors=d, steps=spec.cap)
        normal = normal.model_copy(
            update={"name": normal.name.replace(f"-e{spec.intervals[0]}", "")}
        )
        graded = {
            every: distracted_chain(n, every=every, distractors=d, steps=spec.cap)
            for every in spec.intervals
        }
        for preset in spec.presets:
            agent = f"ml@{preset}"
            for i, seed in enumerate(spec.seeds):
                tasks.append(RunSpec.build(normal, agent=agent, mode="normal", seed_index=i,
                                           seed=seed, steps=spec.cap))
            for sc in graded.values():
                for i, seed in enumerate(spec.seeds):
                    tasks.append(RunSpec.build(sc, agent=agent, mode="graded", seed_index=i,
                                               seed=seed, steps=spec.cap))
    return tasks


def run_until_learned(task: RunSpec) -> Record:
    """Run ``task`` (an ML run) until it has learned everything or ``task.steps`` steps.

    The same world and agent generators as :func:`cogarch.runner.run`, so ``learned_all_at``
    equals a full-length run's.
    """
    from cogarch.agents import GraphAgent, make_agent
    from cogarch.evaluation import LearnedAllTracker
    from cogarch.runner import agent_rng_pair
    from cogarch.world import World, sealed_rules

    # The runner's loop, stopped once everything is learned (its check hook can only abort).
    scenario = task.world_scenario()
    world = World(scenario, mode=task.mode)
    agent = make_agent(task.agent, params=task.params(scenario), rules=world.rules)
    if not isinstance(agent, GraphAgent):
        raise ValueError(f"{task.label}: the surface needs an agent with a concept graph")
    world_rng, agent_rng = agent_rng_pair(task.seed)
    obs = world.reset(rng=world_rng)
    knowledge = world.knowledge()
    tracker = LearnedAllTracker(world.rules)
    levels = len(world.rules.rules)
    steps = 0
    pains: list[float] = []
    start = time.perf_counter()
    with sealed_rules():  # as in the runner: the learner may not read the rules
        agent.reset(knowledge=knowledge, rng=agent_rng)
        for t in range(task.steps):
            action = agent.act(obs)
            after = world.step(action)
            agent.learn(obs, action, after)
            obs = after
            steps = t + 1
            pains.append(sum(after.pains))
            # Step t (counted from 0, like the runner's learned_all_at).
            tracker.update(agent.concept_graph, agent.graph_revision, t)
            if tracker.learned_all_at is not None:
                break
    pain = np.asarray(pains, dtype=float)
    return {
        "run_id": task.run_id,
        "scenario_hash": task.scenario_hash,
        "seed_index": task.seed_index,
        "scenario": task.scenario_name,
        "agent": task.label,
        "mode": task.mode,
        "seed": task.seed,
        "steps": task.steps,  # the planned length (the cap); steps_run says where it stopped
        "learned_all_at": tracker.learned_all_at,
        "converged_at": None,  # not measured: the run stops when learning is done
        "tail_pain": round(float(pain[-max(1, len(pain) // 4):].mean()), 6) if steps else 0.0,
        "mean_pain": round(float(pain.mean()), 6) if steps else 0.0,
        "threshold": sum(p.threshold for p in scenario.pains.values()),
        "steps_per_second": None,
        "elapsed_seconds": round(time.perf_counter() - start, 3),
        "pain_moving_average": [],
        "graph": {
            "nodes": agent.concept_graph.number_of_nodes(),
            "edges": agent.concept_graph.number_of_edges(),
        },
        "version": __version__,
        "steps_run": steps,
        "levels": levels,
        "every": scenario.environment.every,
        "preset": task.preset,
        "distractors": len(scenario.sensors) - levels,
    }


class _Until:
    """A backend that maps :func:`run_until_learned` instead of a full run."""

    def __init__(self, backend: Backend, fn: Execute = run_until_learned) -> None:
        self._backend, self._fn = backend, fn
        self.name = backend.name
        self.workers = getattr(backend, "workers", 1)

    def map_unordered(
        self, tasks: Iterable[RunSpec], fn: Execute | None = None
    ) -> Iterator[tuple[RunSpec, Record]]:
        return self._backend.map_unordered(tasks, self._fn)

    def __enter__(self) -> _Until:
        self._backend.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self._backend.__exit__(*exc)


def run_surface(
    spec: SurfaceSpec, *, work_dir: Path | None, backend: Backend, on_result: OnResult | None = None
) -> SweepOutcome:
    """Run (or resume from ``work_dir``, also one of an earlier surface) every run of it."""
    return run_sweep(
        plan_surface(spec),
        backend=_Until(backend),
        out_dir=work_dir,
        specs=[
            {
                "name": spec.name,
                **{k: list(v) if isinstance(v, tuple) else v for k, v in spec.__dict__.items()},
            }
        ],
        on_result=on_result,
        replan=True,
    )


# ---------------------------------------------------------------------------------------------
# The surface as numbers
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Cell:
    """One (levels, interval, preset) cell: medians over seeds; None where a run did not learn."""

    levels: int
    every: int
    preset: str
    normal: float | None
    graded: float | None
    normal_learned: int
    graded_learned: int
    runs: int
    cap: int

    @property
    def ratio(self) -> float | None:
        """Graded over normal median ``learned_all_at``, from step 0 (< 1: graded is faster).

        A side that did not learn in every run counts at the cap, so the ratio is a bound then.
        """
        if self.normal_learned == 0 and self.graded_learned == 0:
            return None
        g = self.graded if self.graded is not None else float(self.cap)
        n = self.normal if self.normal is not None else float(self.cap)
        return g / n


def _median(values: Sequence[int | None], cap: int) -> tuple[float | None, int]:
    """Median with runs that did not learn counted at the cap; None when none learned."""
    learned = [v for v in values if v is not None]
    if not learned:
        return None, 0
    return float(np.median([cap if v is None else v for v in values])), len(learned)


def cells(records: Sequence[Record], spec: SurfaceSpec) -> list[Cell]:
    """Every cell of the surface from its run records."""
    out = []
    for n in spec.levels:
        for preset in spec.presets:
            mine = [r for r in records if r["preset"] == preset and r["levels"] == n]
            normal = [r["learned_all_at"] for r in mine if r["mode"] == "normal"]
            nm, nl = _median(normal, spec.cap)
            for every in spec.intervals:
                graded = [
                    r["learned_all_at"]
                    for r in mine
                    if r["mode"] == "graded" and r["every"] == every
                ]
                gm, gl = _median(graded, spec.cap)
                out.append(Cell(n, every, preset, nm, gm, nl, gl, len(graded), spec.cap))
    return out


def ratio_grid(cell_list: Sequence[Cell], spec: SurfaceSpec, preset: str) -> np.ndarray:
    """graded/normal per (levels, interval) of one preset, NaN where neither side learned."""
    at = {(c.levels, c.every): c.ratio for c in cell_list if c.preset == preset}
    return np.array(
        [[np.nan if at.get((n, e)) is None else at[(n, e)] for e in spec.intervals]
         for n in spec.levels],
        dtype=float,
    )


def last_stage_at(levels: int, every: int) -> int:
    """When the default graded chain shows its last level: ``(levels - 2) * every``."""
    return max(0, levels - 2) * every


def wins_from_step_0(cell_list: Sequence[Cell]) -> list[Cell]:
    """The cells where graded ML learned everything sooner than normal ML, counted from step 0."""
    return [c for c in cell_list if c.ratio is not None and c.ratio < 1.0]


__all__ = [
    "CAP",
    "Cell",
    "SurfaceSpec",
    "cells",
    "distracted_chain",
    "last_stage_at",
    "plan_surface",
    "ratio_grid",
    "run_surface",
    "run_until_learned",
    "wins_from_step_0",
]


# ---------------------------------------------------------------------------------------------
# Tables and sentences
# ---------------------------------------------------------------------------------------------


def _steps(value: float | None, learned: int, runs: int) -> str:
    if value is None:
        return f"never (0/{runs})"
    more = "" if learned == runs else f", {learned}/{runs} learned"
    return f"{value:,.0f}{more}"


def surface_header(spec: SurfaceSpec) -> list[str]:
    return ["levels", "normal (median)", *(f"every {e}" for e in spec.intervals)]


def surface_rows(cell_list: Sequence[Cell], spec: SurfaceSpec, preset: str) -> list[list[str]]:
    """One row per level: normal's median, then graded/normal (graded's median) per interval."""
    rows = []
    for n in spec.levels:
        mine = [c for c in cell_list if c.levels == n and c.preset == preset]
        if not mine:
            continue
        first = mine[0]
        row = [str(n), _steps(first.normal, first.normal_learned, len(spec.seeds))]
        for c in sorted(mine, key=lambda c: spec.intervals.index(c.every)):
            ratio = "-" if c.ratio is None else f"{c.ratio:.2f}"
            row.append(f"{ratio} ({_steps(c.graded, c.graded_learned, c.runs)})")
        rows.append(row)
    return rows


def where_graded_wins(cell_list: Sequence[Cell], spec: SurfaceSpec, preset: str) -> str:
    """A sentence: the cells where graded ML learns everything sooner, counted from step 0."""
    mine = [c for c in cell_list if c.preset == preset]
    wins = wins_from_step_0(mine)
    if not wins:
        return f"graded wins in none of the {len(mine)} cells"
    parts = []
    for n in spec.levels:
        at = [c.every for c in wins if c.levels == n]
        if at:
            parts.append(f"{n} levels with a stage every {', '.join(map(str, at))} steps")
    never = [n for n in spec.levels if not any(c.levels == n for c in wins)]
    text = f"graded wins in {len(wins)} of the {len(mine)} cells: " + "; ".join(parts)
    if never:
        text += f"; at {', '.join(map(str, never))} levels it never wins"
    return text
