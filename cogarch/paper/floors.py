"""Floors for the reproduction's tables: the exact optimum where it can be computed, a searched
oracle elsewhere, and the hard bound ``rate`` everywhere.

- *exact* (small chains): :func:`cogarch.paper.optimum.exact_floor`, the average-pain optimal
  policy of the true model, bracketed by two bounded models (their gap is shown).
- *searched oracle* (every chain): the oracle (backward planning on the true rules) with its
  one parameter ``scarce`` chosen by search on simulated runs of the true world, on seeds the
  evaluation never uses: a ``cogarch tune oracle`` study per chain, every point of the oracle's
  declared grid run to its end (no pruning). It is a policy that exists, so it is an upper
  bound on the floor, not the floor.
- *rate*: pain after a step is at least the sum of the pains' rates, whatever the policy.

The search studies live in ``search/levels-N/study.db`` (resumable, like any study); the
evaluation runs go through :func:`cogarch.experiments.sweep.run_sweep` (resumable) in ``eval/``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cogarch.paper.optimum import Floor, exact_floor, rate_bound
from cogarch.experiments.backends import Backend
from cogarch.experiments.sweep import OnResult, run_sweep
from cogarch.experiments.tasks import derive_seeds
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario
from cogarch.tuning.study import TuneSetup, grid_of, run_study, studies_in_processes
from cogarch.tuning.study import tuning_seeds

#: Chains small enough for the exact floor in seconds (5 levels takes minutes: 122,451 states).
EXACT_LEVELS = (2, 3, 4)
#: Seeds of the search runs: the tuning seeds, never used by an evaluation (those come from
#: SeedSequence).
SEARCH_SEEDS = tuple(tuning_seeds(3))
#: Where a chain's search study lives under the floors' ``search/`` folder.
SEARCH_FOLDER = "levels-{levels}"
SEARCH_STEPS = 10_000
SEARCHED_LABEL = "oracle (searched)"
#: ML presets compared with the exact floor on the small chains.
ML_PRESETS = ("paper", "extended")


@dataclass(frozen=True)
class FloorSetup:
    """Which chains get which floor, and the evaluation seeds (shared with the reproduction)."""

    exact_levels: tuple[int, ...] = EXACT_LEVELS
    levels: tuple[int, ...] = (6, 10, 14, 18)
    seeds: int = 10
    base_seed: int = 0
    steps: int | None = None
    search_seeds: tuple[int, ...] = SEARCH_SEEDS
    search_steps: int = SEARCH_STEPS

    def search_setup(self, levels: int) -> TuneSetup:
        """The study that picks ``scarce`` for one chain: normal worlds, the search seeds."""
        return TuneSetup("oracle", chain_scenario(levels), mode="normal",
                         steps=self.search_steps, seeds=self.search_seeds)

    @property
    def grid(self) -> tuple[float, ...]:
        """The values of ``scarce`` searched: the oracle's declared grid."""
        points = grid_of(self.search_setup(2).space())
        if points is None or list(points) != ["scarce"]:
            raise ValueError("the oracle's search space is no longer a grid over scarce")
        return tuple(float(x) for x in points["scarce"])


@dataclass(frozen=True)
class Label:
    """What one evaluation run is: chain size and the agent as the tables name it."""

    levels: int
    agent: str  # "oracle", "oracle (searched)", "ML paper", "ML extended"


@dataclass(frozen=True)
class FloorResult:
    """Everything the floor tables need."""

    setup: FloorSetup
    exact: dict[int, Floor]
    chosen: dict[int, float]  # levels -> searched scarce
    search: dict[int, dict[float, float]]  # levels -> scarce -> mean tail pain on search seeds
    runs: dict[Label, list[Record]] = field(default_factory=dict)
    rate: dict[int, float] = field(default_factory=dict)
    ran: int = 0  # runs made now (search and evaluation)
    skipped: int = 0  # runs found on disk

    def tail(self, levels: int, agent: str) -> tuple[float, float, int] | None:
        """Mean and sd of the tail pain over seeds, and the run count (None if not run)."""
        rs = self.runs.get(Label(levels, agent))
        if not rs:
            return None
        tails = np.array([r["tail_pain"] for r in rs], dtype=float)
        return float(tails.mean()), float(tails.std(ddof=1)) if len(tails) > 1 else 0.0, len(tails)


def search_runs(setup: FloorSetup) -> int:
    """Runs the searches make in all: every grid point on every search seed, every chain."""
    chains = dict.fromkeys((*setup.exact_levels, *setup.levels))
    return len(chains) * len(setup.grid) * len(setup.search_seeds)


def search(setup: FloorSetup, levels: int, folder: Path,
           storage: str | None = None) -> tuple[dict[float, float], int]:
    """Mean tail pain per ``scarce`` on the search seeds for one chain (its study in
    ``folder``, or in ``storage`` named after the folder; continued if there), and the runs
    made now."""
    from optuna.trial import TrialState

    grid = setup.grid
    before: list[int] = []
    study = run_study(
        setup.search_setup(levels), folder, trials=len(grid), prune=False, storage=storage,
        study_name=f"reproduce-search-{folder.name}",
        on_open=lambda st: before.append(
            len(st.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)))
        ),
    )
    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    values = {float(t.user_attrs["overrides"]["scarce"]): float(t.value)  # type: ignore[arg-type]
              for t in done}
    missing = [x for x in grid if x not in values]
    if missing:
        raise RuntimeError(f"{folder}: the search left scarce {missing} without a value")
    return {x: values[x] for x in grid}, (len(done) - before[0]) * len(setup.search_seeds)


def eval_tasks(setup: FloorSetup, chosen: dict[int, float]) -> list[tuple[Label, RunSpec]]:
    """Graded runs on the evaluation seeds: the searched oracle on every chain; the default
    oracle and both ML presets on the small chains (the big ones are in the main sweep)."""
    seeds = derive_seeds(setup.base_seed, setup.seeds)
    out: list[tuple[Label, RunSpec]] = []

    def add(label: Label, n: int, agent: str, overrides: dict[str, float] | None = None) -> None:
        sc = chain_scenario(n)
        for i, seed in enumerate(seeds):
            out.append((label, RunSpec.build(sc, agent=agent, mode="graded", seed_index=i,
                                             seed=seed, steps=setup.steps,
                                             overrides=overrides)))

    for n in dict.fromkeys((*setup.exact_levels, *setup.levels)):
        add(Label(n, SEARCHED_LABEL), n, "oracle", {"scarce": chosen[n]})
    for n in setup.exact_levels:
        add(Label(n, "oracle"), n, "oracle")
        for preset in ML_PRESETS:
            add(Label(n, f"ML {preset}"), n, f"ml@{preset}")
    return out


def backend_workers(backend: Backend) -> int:
    """How many local processes a study stage may use: the backend's worker count, at least 1
    (on a Dask backend the studies run as its tasks instead)."""
    return max(1, int(getattr(backend, "workers", 1) or 1))


def run_floors(
    setup: FloorSetup, *, work_dir: Path, backend: Backend, on_result: OnResult | None = None,
    storage: str | None = None,
) -> FloorResult:
    """Search, then evaluate, then solve the small chains exactly (each study and sweep
    resumable; a folder of an earlier setup, e.g. fewer seeds, is reused).

    The searches run one chain per process, in ``backend``'s number of local processes, or one
    chain per task on a Dask backend, their studies in ``storage`` when given; the evaluation
    runs on ``backend``.
    """
    chains = dict.fromkeys((*setup.exact_levels, *setup.levels))
    calls = {n: (search, (setup, n, work_dir / "search" / SEARCH_FOLDER.format(levels=n),
                          storage))
             for n in chains}
    found: dict[int, dict[float, float]] = {}
    searched_now = 0
    for n, (values, made) in studies_in_processes(calls, workers=backend_workers(backend),
                                                  backend=backend):
        found[n] = values
        searched_now += made
    found = {n: found[n] for n in chains}  # chain order, not the order the studies ended in
    # Ties go to the smaller scarce, whatever order the grid sampler ran the points in.
    chosen = {n: min(row, key=lambda x: (row[x], x)) for n, row in found.items()}
    labelled = eval_tasks(setup, chosen)
    e_out = run_sweep(
        [t for _, t in labelled], backend=backend, out_dir=work_dir / "eval", on_result=on_result,
        replan=True,
    )
    runs: dict[Label, list[Record]] = {}
    for (label, _), record in zip(labelled, e_out.records, strict=True):
        runs.setdefault(label, []).append(record)
    exact = {n: exact_floor(chain_scenario(n), max_used=6, tol=1e-9) for n in setup.exact_levels}
    rate = {n: rate_bound(chain_scenario(n)) for n in (*setup.exact_levels, *setup.levels)}
    searched = search_runs(setup)
    return FloorResult(setup, exact, chosen, found, runs, rate, ran=searched_now + e_out.ran,
                       skipped=searched - searched_now + e_out.skipped)


# ---------------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------------

SEARCHED = SEARCHED_LABEL


def floor_of(result: FloorResult, levels: int) -> tuple[float, str]:
    """The floor a table uses for ``levels`` and its kind: exact where solved, else searched."""
    if levels in result.exact:
        f = result.exact[levels]
        return f.gain, f"exact optimum (value iteration, within {max(f.gap, 1e-12):.0e})"
    tail = result.tail(levels, SEARCHED)
    if tail is None:
        raise KeyError(f"no floor for {levels} levels")
    return tail[0], (
        f"searched oracle (scarce {result.chosen[levels]:g}): a policy that exists, so an "
        "upper bound on the optimum"
    )


def largest_ratio_text(result: FloorResult, levels: int, cap: float = 1.0) -> str:
    """Cap over the floor: the largest tail ratio a pair of agents can show where the floor is
    the exact optimum; where it is the searched oracle (an upper bound on the optimum), only a
    lower bound on that largest ratio, written ``≥``."""
    value, _ = floor_of(result, levels)
    return f"{cap / value:.3g}" if levels in result.exact else f"≥ {cap / value:.3g}"


def mean_sd(values: Sequence[float]) -> str:
    if not values:
        return "-"
    a = np.asarray(values, dtype=float)
    sd = float(a.std(ddof=1)) if len(a) > 1 else 0.0
    return f"{a.mean():.4f} ± {sd:.4f}"


def floor_rows(
    result: FloorResult,
    records: Sequence[Record],
    *,
    ml_agents: Sequence[str],
    cap: float = 1.0,
) -> list[list[str]]:
    """One row per chain: the floor and its kind, the hard bound, the oracles and ML presets.

    Small chains take every agent from the floor runs; the paper chains take the default oracle
    and the ML presets from the reproduction's graded records (``records``).
    """
    rows = []
    for n in dict.fromkeys((*result.setup.exact_levels, *result.setup.levels)):
        value, kind = floor_of(result, n)
        searched = [r["tail_pain"] for r in result.runs.get(Label(n, SEARCHED), [])]
        if n in result.setup.exact_levels:
            oracle = [r["tail_pain"] for r in result.runs.get(Label(n, "oracle"), [])]
            mls = [
                [r["tail_pain"] for r in result.runs.get(Label(n, f"ML {p}"), [])]
                for p in ML_PRESETS
            ]
        else:
            name = f"paper-{n}"
            mine = [r for r in records if r["scenario"] == name and r["mode"] == "graded"]
            oracle = [r["tail_pain"] for r in mine if r["agent"] == "oracle"]
            mls = [[r["tail_pain"] for r in mine if r["agent"] == a] for a in ml_agents]
        rate = result.rate[n]
        rows.append(
            [
                str(n),
                f"{value:.4f}",
                kind,
                f"{mean_sd(searched)} (scarce {result.chosen[n]:g})",
                mean_sd(oracle),
                *(mean_sd(m) for m in mls),
                f"{rate:.4f}",
                largest_ratio_text(result, n, cap),
                f"{cap / rate:.3g}",
            ]
        )
    return rows


FLOOR_HEADER = (
    "levels",
    "floor",
    "kind of floor",
    "searched oracle",
    "oracle (scarce 0.5)",
    "ML paper",
    "ML extended",
    "rate (hard bound)",
    "largest ratio: cap / floor",
    "ceiling: cap / rate",
)
