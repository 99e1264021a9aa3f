"""An Optuna study of one agent on one scenario: the library side of ``cogarch tune``.

- **Search space**: what the agent's parameter model declares (:mod:`cogarch.agents.search`).
- **Seeds**: the tuning seeds are ``1001, 1002, ...`` (:func:`tuning_seeds`), the rule the
  reproduction's floors already use for the oracle's search (small fixed integers), while every
  evaluation seed is derived from ``SeedSequence(base_seed)`` (63-bit values,
  :func:`cogarch.experiments.tasks.derive_seeds`), and the built-in scenarios' own seeds are
  below 1001; the tests check that none of them is a tuning seed.
- **Objective**: the mean tail pain (mean pain over the last 25 % of the steps) over the tuning
  seeds; each trial's runs go through :func:`cogarch.run.loop.run_spec`, seed after seed.
- **Pruning**: a :class:`~cogarch.run.callbacks.ReportEvery` callback reports, every tenth of a run,
  the mean pain over every step the trial has run so far (all its seeds, in the same order in
  every trial, so a step number means the same budget in every trial); the pruner
  (:func:`pruner`) stops a trial whose latest value is worse than the median of the completed
  trials at the same step, after :data:`PRUNER_STARTUP` completed trials and half of the first
  run.
  The mean so far counts exploration, which the tail does not: the pruner can stop a trial
  that explores long and would have ended well. That is the price of stopping early.
- **Defaults first**: a sampled study's first trial is the agent's own resolved parameters
  (:func:`default_point`), so its best trial is never worse than the defaults on the tuning
  seeds; a grid study tries every point, and asking it for more trials than points runs none.
- **Reproducible**: a :class:`optuna.samplers.TPESampler` seeded with the study's seed (a
  :class:`optuna.samplers.GridSampler` for a small finite space such as the oracle's) and
  trials run one after another, so the same seed gives the same trials, parameters and values.
- **Resumable**: the study lives in ``DIR/study.db`` (SQLite, Optuna's RDB storage, which
  ``optuna-dashboard`` opens). Opening it again continues it up to the total number of trials
  asked; a trial left RUNNING by a killed process is marked FAIL and its parameters are tried
  again first. A resumed study's sampler restarts from its seed, so the trials after the
  resume are not the ones an uninterrupted study would have run.
- **Identity**: the agent, scenario (name and hash), mode, steps, tuning seeds, sampler seed
  and search space are the study's user attributes; a database of another study is refused.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from cogarch.agents.search import Choice, Dimension, FloatRange, IntRange, dimension_name
from cogarch.errors import CogarchError

if TYPE_CHECKING:
    import optuna

    from cogarch.scenario.model import Scenario

#: The name of the one study in a ``study.db``.
STUDY_NAME = "cogarch-tune"
#: Version of the study's user attributes (bumped when their meaning changes). 2: the first
#: trial of a sampled study is the agent's defaults.
FORMAT = 2
#: First tuning seed; trial runs use ``TUNING_SEED_BASE + i`` for seed ``i``.
TUNING_SEED_BASE = 1001
#: Most tuning seeds a study may use.
MAX_TUNING_SEEDS = 100
#: Trials that always run to the end before the pruner may stop one.
PRUNER_STARTUP = 3
#: Trials the TPE sampler draws at random before it models the results.
SAMPLER_STARTUP = 5
#: Most points of a finite space searched point by point (:func:`sampler`).
MAX_GRID = 100
#: Intermediate values per run (every tenth of it).
REPORTS_PER_RUN = 10


class TuneError(CogarchError):
    """Bad input to a study: unknown agent, empty space, a database of another study."""


def tuning_seeds(count: int) -> list[int]:
    """The ``count`` tuning seeds: ``1001, 1002, ...`` (disjoint from every evaluation seed)."""
    if not 1 <= count <= MAX_TUNING_SEEDS:
        raise TuneError(f"--seeds {count}: expected 1 to {MAX_TUNING_SEEDS}")
    return [TUNING_SEED_BASE + i for i in range(count)]


@dataclass(frozen=True)
class TuneSetup:
    """One study: the agent (``NAME[@PRESET]``), the world, the budget and the seeds."""

    agent: str
    scenario: Scenario
    mode: str
    steps: int
    seeds: tuple[int, ...]
    seed: int = 0  # the sampler's

    def identity(self) -> dict[str, Any]:
        """What a study's database must agree on to be continued by this setup."""
        from cogarch.run.spec import scenario_hash

        return {
            "format": FORMAT,
            "agent": self.agent,
            "scenario": self.scenario.name,
            "scenario_hash": scenario_hash(self.scenario),
            "mode": self.mode,
            "steps": self.steps,
            "seeds": list(self.seeds),
            "sampler_seed": self.seed,
            "space": [dimension_name(d) for d in self.space()],
        }

    def space(self) -> tuple[Dimension, ...]:
        """The agent's declared search space (an empty one is a :class:`TuneError`)."""
        from cogarch.agents import AgentSpec, agent_entry
        from cogarch.agents.search import search_space

        spec = AgentSpec.parse(self.agent)
        dims = search_space(agent_entry(spec.name).classes()[1])
        if not dims:
            raise TuneError(
                f"agent {spec.name!r}: empty search space (its parameters declare no "
                "SEARCH_SPACE), nothing to tune"
            )
        return dims

    def base_values(self) -> dict[str, Any]:
        """The agent's resolved parameters (scenario block, preset) as plain values."""
        from cogarch.agents import AgentSpec
        from cogarch.run.spec import resolve_params

        return resolve_params(self.scenario, AgentSpec.parse(self.agent)).model_dump()


def overrides_of(
    params: Mapping[str, Any], dims: tuple[Dimension, ...], base: Mapping[str, Any]
) -> dict[str, Any]:
    """A trial's sampled values (by dimension name) as parameter overrides (by field).

    A tuple element (``vigilance[0]``) becomes the whole tuple, the other elements from ``base``.
    """
    out: dict[str, Any] = {}
    for dim in dims:
        value = params[dimension_name(dim)]
        if isinstance(dim, FloatRange) and dim.step is not None:
            value = round(value, 10)  # a grid point, not 0.30000000000000004
        if isinstance(dim, FloatRange) and dim.index is not None:
            whole = list(out.get(dim.field, base[dim.field]))
            whole[dim.index] = value
            out[dim.field] = whole
        else:
            out[dim.field] = value
    return out


def suggest(trial: optuna.Trial, dims: tuple[Dimension, ...]) -> dict[str, Any]:
    """Sample every dimension of ``dims`` in ``trial``; values by dimension name."""
    values: dict[str, Any] = {}
    for dim in dims:
        name = dimension_name(dim)
        if isinstance(dim, IntRange):
            values[name] = trial.suggest_int(name, dim.low, dim.high, log=dim.log)
        elif isinstance(dim, FloatRange):
            values[name] = trial.suggest_float(
                name, dim.low, dim.high, log=dim.log, step=dim.step
            )
        elif isinstance(dim, Choice):
            values[name] = trial.suggest_categorical(name, list(dim.values))
    return values


@dataclass
class Objective:
    """Mean tail pain over the tuning seeds of the parameters a trial samples."""

    setup: TuneSetup
    dims: tuple[Dimension, ...]
    base: dict[str, Any]

    def __call__(self, trial: optuna.Trial) -> float:
        import optuna

        from cogarch.run.callbacks import ReportEvery
        from cogarch.run.loop import run_spec
        from cogarch.run.spec import RunSpec

        s = self.setup
        overrides = overrides_of(suggest(trial, self.dims), self.dims, self.base)
        trial.set_user_attr("overrides", overrides)
        every = max(1, s.steps // REPORTS_PER_RUN)
        done_sum, tails = 0.0, []
        for i, seed in enumerate(s.seeds):
            spec = RunSpec.build(s.scenario, agent=s.agent, mode=s.mode, seed_index=i,
                                 seed=seed, steps=s.steps, overrides=overrides)
            before = i * s.steps

            def report(t: int, mean: float, before: int = before, done: float = done_sum) -> bool:
                trial.report((done + mean * t) / (before + t), before + t)
                return not trial.should_prune()

            result = run_spec(spec, scenario=s.scenario,
                              callbacks=[ReportEvery(report, every=every)])
            if result.record.get("stopped_by") == ReportEvery.name:
                raise optuna.TrialPruned()
            done_sum += result.pain_total
            tails.append(float(result.record["tail_pain"]))
            if i + 1 < len(s.seeds):  # the boundary between two runs is a report step too
                trial.report(done_sum / (before + s.steps), before + s.steps)
                if trial.should_prune():
                    raise optuna.TrialPruned()
        trial.set_user_attr("tail_pains", tails)
        return sum(tails) / len(tails)


def pruner(*, startup: int, warmup: int) -> optuna.pruners.BasePruner:
    """Stop a trial whose latest value is above the median of the completed trials' values at
    the same step, once ``startup`` trials completed and after step ``warmup``.

    Not Optuna's :class:`~optuna.pruners.MedianPruner`: that one compares the trial's *best*
    value over all its steps, and the mean pain so far starts near 0 and rises as a graded run
    reveals its levels, so the best value is always an early one and no trial was ever pruned
    (measured on paper-6 at 2,000 steps).
    """
    import optuna
    from optuna.trial import TrialState

    class LatestMedianPruner(optuna.pruners.BasePruner):
        def prune(self, study: optuna.Study, trial: optuna.trial.FrozenTrial) -> bool:
            step = trial.last_step
            if step is None or step < warmup:
                return False
            done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
            others = sorted(t.intermediate_values[step] for t in done
                            if step in t.intermediate_values)
            if len(done) < startup or not others:
                return False
            n = len(others)
            median = (others[(n - 1) // 2] + others[n // 2]) / 2
            return trial.intermediate_values[step] > median

    return LatestMedianPruner()


@contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """Hold ``folder/study.lock`` while the study runs: two processes may not both run it."""
    try:
        import fcntl
    except ImportError:  # no advisory locks on this platform: run unguarded
        yield
        return
    path = folder / "study.lock"
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise TuneError(f"{folder}: another cogarch tune is running this study") from None
        yield
    finally:
        os.close(fd)


def _storage(db: Path) -> optuna.storages.RDBStorage:
    import optuna
    import sqlalchemy.exc

    try:
        # a reader (optuna-dashboard) may hold the file for a moment: wait, do not fail
        return optuna.storages.RDBStorage(
            f"sqlite:///{db.resolve()}", engine_kwargs={"connect_args": {"timeout": 60}}
        )
    except (sqlalchemy.exc.SQLAlchemyError, RuntimeError, ValueError) as exc:
        raise TuneError(f"{db}: not a study database Optuna can open ({exc})") from None


def grid_of(dims: tuple[Dimension, ...]) -> dict[str, list[Any]] | None:
    """Every point of ``dims`` by dimension name when each is finite (integers, a stepped
    float, a choice) and there are at most :data:`MAX_GRID` points; else None."""
    grid: dict[str, list[Any]] = {}
    size = 1
    for dim in dims:
        if isinstance(dim, IntRange) and not dim.log:
            values: list[Any] = list(range(dim.low, dim.high + 1))
        elif isinstance(dim, FloatRange) and dim.step is not None and not dim.log:
            n = int(round((dim.high - dim.low) / dim.step))
            values = [round(dim.low + k * dim.step, 10) for k in range(n + 1)]
        elif isinstance(dim, Choice):
            values = list(dim.values)
        else:
            return None
        grid[dimension_name(dim)] = values
        size *= len(values)
    return grid if size <= MAX_GRID else None


def sampler(dims: tuple[Dimension, ...], *, seed: int) -> optuna.samplers.BaseSampler:
    """A grid sampler (every point once, in an order drawn from ``seed``) for a small finite
    space, such as the oracle's ``scarce`` on the floors' grid; else TPE seeded with ``seed``."""
    import optuna

    grid = grid_of(dims)
    if grid is not None:
        return optuna.samplers.GridSampler(grid, seed=seed)
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=SAMPLER_STARTUP)


def _study(
    setup: TuneSetup, storage: optuna.storages.RDBStorage, *, sampler_seed: int,
    prune: bool = True,
) -> optuna.Study:
    """The study in ``storage`` (created if absent) with the sampler and pruner of ``setup``
    (no pruner when ``prune`` is False: every trial runs to its end)."""
    import optuna

    return optuna.create_study(
        storage=storage,
        study_name=STUDY_NAME,
        direction="minimize",
        load_if_exists=True,
        sampler=sampler(setup.space(), seed=sampler_seed),
        pruner=(pruner(startup=PRUNER_STARTUP, warmup=max(1, setup.steps // 2)) if prune
                else optuna.pruners.NopPruner()),
    )


def default_point(dims: tuple[Dimension, ...], base: Mapping[str, Any]) -> dict[str, Any] | None:
    """The agent's resolved parameters as a point of ``dims`` (by dimension name), or None when
    one of them lies outside its dimension (then the defaults cannot be a trial)."""
    point: dict[str, Any] = {}
    for dim in dims:
        value = base[dim.field]
        if isinstance(dim, FloatRange) and dim.index is not None:
            value = value[dim.index]
        if isinstance(dim, Choice):
            if value not in dim.values:
                return None
        elif isinstance(dim, (IntRange, FloatRange)):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return None
            if not dim.low <= value <= dim.high:
                return None
            if isinstance(dim, FloatRange) and dim.step is not None:
                k = (value - dim.low) / dim.step
                if abs(k - round(k)) > 1e-9:
                    return None
        point[dimension_name(dim)] = value
    return point


def open_study(setup: TuneSetup, db: Path, *, prune: bool = True) -> optuna.Study:
    """The study in ``db``: created if absent, else checked to be ``setup``'s own.

    A new study's first trial is the agent's defaults (when they lie in the space), so the
    best trial is never worse than the defaults on the tuning seeds.

    Trials a killed process left RUNNING are marked FAIL and their parameters queued to be
    tried again.
    """
    import optuna

    identity = setup.identity()
    existed = db.exists() and db.stat().st_size > 0
    storage = _storage(db)
    names = [s.study_name for s in optuna.get_all_study_summaries(storage)] if existed else []
    if existed and STUDY_NAME not in names:
        raise TuneError(
            f"{db}: holds no cogarch tune study (studies: {', '.join(names) or 'none'}); "
            "give another --out"
        )
    study = _study(setup, storage, sampler_seed=setup.seed, prune=prune)
    found = study.user_attrs
    if not found:
        if study.trials:
            raise TuneError(f"{db}: a study without cogarch's attributes; give another --out")
        for key, value in identity.items():
            study.set_user_attr(key, value)
        dims = setup.space()
        point = default_point(dims, setup.base_values())
        if point is not None and grid_of(dims) is None:  # a grid tries every point anyway
            study.enqueue_trial(point, user_attrs={"defaults": True})
    else:
        differ = [k for k in identity if found.get(k) != identity[k]]
        if differ:
            said = ", ".join(f"{k} {found.get(k)!r} (asked: {identity[k]!r})" for k in differ)
            raise TuneError(
                f"{db}: a study of another setup: {said}; give another --out, or the same "
                "agent, scenario, --mode, --steps, --seeds and --seed"
            )
    _retry_stale(study)
    return study


def _retry_stale(study: optuna.Study) -> None:
    """Mark the trials left RUNNING as FAIL; queue what they had drawn to be tried first.

    A kill can land between two draws, so a stale trial may hold only some parameters;
    its retry keeps those and draws the rest afresh.
    """
    from optuna.trial import TrialState

    storage = study._storage  # the public API has no way to fail another process's trial
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
        if t.params:
            study.enqueue_trial(t.params, user_attrs={"retry_of": t.number})


def finished(study: optuna.Study) -> int:
    """Trials that count towards the total: completed and pruned ones."""
    from optuna.trial import TrialState

    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def write_best(setup: TuneSetup, folder: Path, best: Best) -> Path:
    """Write ``folder/best.yaml``: the best parameters, and the study they came from."""
    from cogarch.agents import AgentSpec
    from cogarch.run.params import write_params

    path = folder / "best.yaml"
    write_params(
        path,
        AgentSpec.parse(setup.agent).name,
        best.overrides,
        tuned={
            "agent": setup.agent,
            "scenario": setup.scenario.name,
            "mode": setup.mode,
            "steps": setup.steps,
            "seeds": list(setup.seeds),
            "sampler_seed": setup.seed,
            "trial": best.number,
            "value": round(best.value, 6),
            "objective": "mean tail pain over the tuning seeds",
            "trials": best.finished,
            "pruned": best.pruned,
        },
    )
    return path


@dataclass(frozen=True)
class Best:
    """The study's best trial: its number, value and parameter overrides."""

    number: int
    value: float
    overrides: dict[str, Any]
    finished: int
    pruned: int


def best_of(study: optuna.Study) -> Best | None:
    """The best completed trial (None when no trial completed)."""
    from optuna.trial import TrialState

    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    if not done:
        return None
    best = min(done, key=lambda t: (t.value, t.number))
    pruned = len(study.get_trials(deepcopy=False, states=(TrialState.PRUNED,)))
    return Best(best.number, float(best.value),  # type: ignore[arg-type]
                dict(best.user_attrs["overrides"]), len(done) + pruned, pruned)


def run_study(
    setup: TuneSetup,
    folder: Path,
    *,
    trials: int,
    timeout: float | None = None,
    workers: int = 1,
    prune: bool = True,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None = None,
    on_open: Callable[[optuna.Study], None] | None = None,
) -> optuna.Study:
    """Run ``setup``'s study in ``folder/study.db`` until ``trials`` trials have finished
    (completed or pruned, counting those of earlier processes) or ``timeout`` seconds pass
    (checked between trials).

    ``workers`` > 1 runs that many trials at once, in processes of their own sharing the
    database (Optuna's way of running a study in parallel). The trials then start in an order
    that depends on timing, each worker's sampler is seeded ``seed + worker``, and the study is
    no longer reproducible from its seed; with one worker it is. ``prune=False`` runs every
    trial to its end (the floors' grid search: every point's value is wanted).
    """
    import optuna

    dims = setup.space()
    if workers < 1:
        raise TuneError(f"--workers {workers}: expected at least 1")
    grid = grid_of(dims)
    if grid is not None:  # every point once: asking for more would re-run points
        trials = min(trials, math.prod(len(v) for v in grid.values()))
    folder.mkdir(parents=True, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    db = folder / "study.db"
    with _locked(folder):
        study = open_study(setup, db, prune=prune)
        if on_open is not None:
            on_open(study)
        left = trials - finished(study)
        if left > 0 and workers == 1:
            objective = Objective(setup, dims, setup.base_values())
            study.optimize(
                objective,
                n_trials=left,
                timeout=timeout,
                callbacks=[] if on_trial is None else [on_trial],
                catch=(),
                gc_after_trial=False,
            )
        elif left > 0:
            _run_workers(setup, db, study, trials=trials, timeout=timeout,
                         workers=min(workers, left), prune=prune, on_trial=on_trial)
    return study


def _run_workers(
    setup: TuneSetup,
    db: Path,
    study: optuna.Study,
    *,
    trials: int,
    timeout: float | None,
    workers: int,
    prune: bool,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None,
) -> None:
    """Run the study's remaining trials in ``workers`` processes; report each finished trial."""
    import multiprocessing
    import time

    from optuna.trial import TrialState

    ctx = multiprocessing.get_context("spawn")
    lock = ctx.Lock()
    deadline = None if timeout is None else time.time() + timeout
    procs = [ctx.Process(target=_worker, args=(setup, str(db), trials, deadline, i, lock, prune),
                         daemon=True) for i in range(workers)]
    seen = {t.number for t in study.get_trials(deepcopy=False)
            if t.state in (TrialState.COMPLETE, TrialState.PRUNED)}
    try:
        for p in procs:
            p.start()
        while True:
            alive = any(p.is_alive() for p in procs)
            for t in study.get_trials(deepcopy=False):
                if t.number not in seen and t.state in (TrialState.COMPLETE, TrialState.PRUNED):
                    seen.add(t.number)
                    if on_trial is not None:
                        on_trial(study, t)
            if not alive:
                break
            time.sleep(0.2)
    finally:
        for p in procs:  # a stop request (Ctrl-C) stops the workers with the command
            if p.is_alive():
                p.terminate()
            p.join()
    failed = [p.exitcode for p in procs if p.exitcode != 0]
    if failed:
        raise RuntimeError(f"{len(failed)} of {workers} tuning workers failed (exit {failed})")


K = TypeVar("K")
R = TypeVar("R")


def studies_in_processes(
    calls: Mapping[K, tuple[Callable[..., R], tuple[Any, ...]]], *, workers: int
) -> Iterator[tuple[K, R]]:
    """Run each ``(function, args)`` of ``calls`` in a spawned process of its own, at most
    ``workers`` at once; yield ``(key, result)`` as each ends.

    For whole studies, one per process: a study's trials run one after another in its
    process, so each stays reproducible from its seed (and a grid sampler, which cannot be
    shared between processes, runs its points in order).
    """
    import concurrent.futures
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(
        max(1, min(workers, len(calls))), mp_context=ctx
    ) as pool:
        futures = {pool.submit(fn, *args): key for key, (fn, args) in calls.items()}
        for fut in concurrent.futures.as_completed(futures):
            yield futures[fut], fut.result()


def _die_with_parent() -> None:
    """On Linux, have the kernel kill this worker when the command dies (even by kill -9), so
    no orphan keeps writing to a study that a rerun continues."""
    import ctypes
    import signal
    import sys

    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass


def _worker(setup: TuneSetup, db: str, trials: int, deadline: float | None, index: int,
            lock: Any, prune: bool = True) -> None:
    """One worker process: ask for a trial while fewer than ``trials`` are finished or
    running, run it, tell its result."""
    import time

    import optuna
    from optuna.trial import TrialState

    _die_with_parent()
    parent = os.getppid()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = _study(setup, _storage(Path(db)), sampler_seed=setup.seed + index, prune=prune)
    objective = Objective(setup, setup.space(), setup.base_values())
    while os.getppid() == parent:
        with lock:
            if deadline is not None and time.time() >= deadline:
                return
            states = [t.state for t in study.get_trials(deepcopy=False)]
            busy = sum(s in (TrialState.COMPLETE, TrialState.PRUNED, TrialState.RUNNING)
                       for s in states)
            if busy >= trials:
                return
            trial = study.ask()
        try:
            value = objective(trial)
        except optuna.TrialPruned:
            study.tell(trial, state=TrialState.PRUNED)
        except BaseException:
            study.tell(trial, state=TrialState.FAIL)
            raise
        else:
            study.tell(trial, value)


__all__ = [
    "Best",
    "Objective",
    "STUDY_NAME",
    "TUNING_SEED_BASE",
    "TuneError",
    "TuneSetup",
    "best_of",
    "default_point",
    "finished",
    "grid_of",
    "open_study",
    "overrides_of",
    "pruner",
    "run_study",
    "sampler",
    "studies_in_processes",
    "suggest",
    "tuning_seeds",
    "write_best",
]
