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

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.experiments.backends import Backend, Execute
from cogarch.experiments.sweep import OnResult, SweepOutcome, run_sweep
from cogarch.experiments.tasks import identified
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Mode, Scenario

LEVELS = (6, 10, 14, 18, 30, 50)
INTERVALS = (25, 50, 100, 250, 500)
PRESETS = ("paper", "extended")
#: Twenty paired seeds: with five, a cell's sign test can never reject at 0.05 (the smallest
#: two-sided p is 2 / 2^5 = 0.0625); with twenty, 15 of 20 seeds one way give p = 0.041.
SEEDS = tuple(range(1, 21))
#: Two-sided level of each cell's paired sign test.
ALPHA = 0.05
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

    The runner's loop with a :class:`~cogarch.run.callbacks.StopWhenLearned` callback, so
    ``learned_all_at`` equals a full-length run's; the record is the runner's (``steps_run``
    says where a stopped run stopped), tagged like every sweep record and with the cell it
    belongs to.
    """
    from cogarch.agents import agent_entry, capabilities
    from cogarch.run.callbacks import StopWhenLearned
    from cogarch.run.loop import run_spec

    if not capabilities(agent_entry(task.agent).classes()[0]).concept_graph:
        raise ValueError(f"{task.label}: the surface needs an agent with a concept graph")
    scenario = task.world_scenario()
    result = run_spec(task, scenario=scenario, callbacks=[StopWhenLearned()])
    levels = len(result.world.rules.rules)
    return {
        **identified(task, result.record),
        "steps_run": result.record.get("steps_run", result.record["steps"]),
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
    """One (levels, interval, preset) cell: medians over seeds; None where a run did not learn.

    ``faster`` and ``slower`` count the seeds on which graded ML learned everything sooner or
    later than normal ML on the same seed (a run that did not learn counts at the cap; ties,
    such as both at the cap, count in neither): the paired sign test reads them.
    """

    levels: int
    every: int
    preset: str
    normal: float | None
    graded: float | None
    normal_learned: int
    graded_learned: int
    runs: int
    cap: int
    faster: int = 0
    slower: int = 0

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

    @property
    def p_value(self) -> float:
        """Two-sided exact sign test on the paired seeds (1.0 with no untied pair)."""
        return sign_test(self.faster, self.slower)

    @property
    def decided(self) -> bool:
        """The paired seeds reject 'graded and normal are equally likely to be faster'."""
        return self.p_value < ALPHA

    @property
    def graded_wins(self) -> bool:
        """Decided, and graded ML was the faster on most paired seeds."""
        return self.decided and self.faster > self.slower


def sign_test(wins: int, losses: int) -> float:
    """Two-sided exact sign test: the probability, if each untied pair were a fair coin, of a
    split at least as uneven as ``wins`` : ``losses``. Chosen over Wilcoxon's signed-rank test
    because a run that never learned is censored at the cap: the sign of its difference is
    known, its size is not."""
    n = wins + losses
    if n == 0:
        return 1.0
    # sum of C(n, i) for i <= min(wins, losses), in exact integers
    total, c = 0, 1
    for i in range(min(wins, losses) + 1):
        total += c
        c = c * (n - i) // (i + 1)
    return min(1.0, 2.0 * total / 2**n)


def _median(values: Sequence[int | None], cap: int) -> tuple[float | None, int]:
    """Median with runs that did not learn counted at the cap; None when none learned."""
    learned = [v for v in values if v is not None]
    if not learned:
        return None, 0
    return float(np.median([cap if v is None else v for v in values])), len(learned)


def _paired_signs(normal: Sequence[Record], graded: Sequence[Record], cap: int) -> tuple[int, int]:
    """Seeds where graded learned sooner, and later, than normal on the same seed."""
    at = {r["seed"]: cap if r["learned_all_at"] is None else r["learned_all_at"] for r in normal}
    faster = slower = 0
    for r in graded:
        if r["seed"] not in at:
            continue
        g = cap if r["learned_all_at"] is None else r["learned_all_at"]
        faster += g < at[r["seed"]]
        slower += g > at[r["seed"]]
    return faster, slower


def cells(records: Sequence[Record], spec: SurfaceSpec) -> list[Cell]:
    """Every cell of the surface from its run records."""
    out = []
    for n in spec.levels:
        for preset in spec.presets:
            mine = [r for r in records if r["preset"] == preset and r["levels"] == n]
            normal_runs = [r for r in mine if r["mode"] == "normal"]
            nm, nl = _median([r["learned_all_at"] for r in normal_runs], spec.cap)
            for every in spec.intervals:
                graded_runs = [r for r in mine if r["mode"] == "graded" and r["every"] == every]
                gm, gl = _median([r["learned_all_at"] for r in graded_runs], spec.cap)
                faster, slower = _paired_signs(normal_runs, graded_runs, spec.cap)
                out.append(Cell(n, every, preset, nm, gm, nl, gl, len(graded_runs), spec.cap,
                                faster, slower))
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


def decided_grid(cell_list: Sequence[Cell], spec: SurfaceSpec, preset: str) -> np.ndarray:
    """Whether each (levels, interval) cell of one preset is decided by its sign test."""
    at = {(c.levels, c.every): c.decided for c in cell_list if c.preset == preset}
    return np.array([[at.get((n, e), False) for e in spec.intervals] for n in spec.levels],
                    dtype=bool)


def wins_from_step_0(cell_list: Sequence[Cell]) -> list[Cell]:
    """The decided cells where graded ML learned everything sooner than normal ML, counted
    from step 0, on most paired seeds."""
    return [c for c in cell_list if c.graded_wins]


__all__ = [
    "ALPHA",
    "CAP",
    "Cell",
    "SurfaceSpec",
    "cells",
    "decided_grid",
    "distracted_chain",
    "last_stage_at",
    "plan_surface",
    "ratio_grid",
    "run_surface",
    "run_until_learned",
    "sign_test",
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
    """One row per level: normal's median, then per interval graded/normal, graded's median and
    the cell's sign test (``undecided`` where p >= ALPHA)."""
    rows = []
    for n in spec.levels:
        mine = [c for c in cell_list if c.levels == n and c.preset == preset]
        if not mine:
            continue
        first = mine[0]
        row = [str(n), _steps(first.normal, first.normal_learned, len(spec.seeds))]
        for c in sorted(mine, key=lambda c: spec.intervals.index(c.every)):
            ratio = "-" if c.ratio is None else f"{c.ratio:.2f}"
            verdict = f"p {c.p_value:.2g}" + ("" if c.decided else ", undecided")
            row.append(
                f"{ratio} ({_steps(c.graded, c.graded_learned, c.runs)}; "
                f"{c.faster}/{c.faster + c.slower} faster, {verdict})"
            )
        rows.append(row)
    return rows


def where_graded_wins(
    cell_list: Sequence[Cell], spec: SurfaceSpec, preset: str, *, explain: bool = True
) -> str:
    """A sentence: of the cells the sign test decides, where graded ML learns everything sooner,
    counted from step 0, and how many cells it leaves undecided (``explain``: name the test)."""
    mine = [c for c in cell_list if c.preset == preset]
    decided = [c for c in mine if c.decided]
    undecided = len(mine) - len(decided)
    wins = wins_from_step_0(mine)
    losses = len(decided) - len(wins)
    rest = f"{undecided} of the {len(mine)} cells undecided" + (
        f" (paired sign test, two-sided, p >= {ALPHA:g})" if explain else ""
    )
    if not decided:
        return f"no cell is decided: {rest}"
    if not wins:
        return f"graded wins in none of the {len(decided)} decided cells (slower in all); {rest}"
    parts = []
    for n in spec.levels:
        at = [c.every for c in wins if c.levels == n]
        if at:
            parts.append(f"{n} levels with a stage every {', '.join(map(str, at))} steps")
    text = (
        f"graded wins in {len(wins)} of the {len(decided)} decided cells: " + "; ".join(parts)
        + f"; it is slower in {losses}; {rest}"
    )
    return text
