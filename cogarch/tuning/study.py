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
- **Budget**: counted in trials' worth of runs (:func:`cost`): a completed trial uses one, a
  pruned trial the share of its runs' steps it ran before the pruner stopped it; a study of
  ``trials`` starts no trial once that much is used (the last one may end past it). So a
  learner whose trials the pruner stops pays for what they ran, not nothing and not a whole
  trial. A grid study ends sooner when every point has been tried.
- **Defaults first**: a sampled study's first trial is the agent's own resolved parameters
  (:func:`default_point`), so its best trial is never worse than the defaults on the tuning
  seeds; a grid study tries every point.
- **Reproducible**: each trial draws with a sampler of its own, seeded from the study's seed
  and the trial's place in the study's sequence (:mod:`cogarch.tuning.sampling`), so a study
  run one trial at a time gives the same sequence of parameters and values from the same seed
  whatever interrupts it (a kill, a reboot, a resume). With several workers, see
  :func:`run_study`.
- **Resumable**: the study lives in ``DIR/study.db`` (SQLite, Optuna's RDB storage, which
  ``optuna-dashboard`` opens) or in a shared storage (:mod:`cogarch.tuning.storage`). Opening
  it again continues it up to the budget; a trial a killed process left running fails, and its
  place in the sequence is taken by the next trial, which draws the same parameters.
- **Identity**: the agent, scenario (name and hash), mode, steps, tuning seeds, sampler seed,
  search space and study format are the study's user attributes; a study of another setup is
  refused.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from cogarch.agents.search import Choice, Dimension, FloatRange, IntRange, dimension_name
from cogarch.tuning.sampling import (
    MAX_GRID,
    SAMPLER_STARTUP,
    grid_of,
    position_of,
    sequence_sampler,
)
from cogarch.tuning.storage import (
    STUDY_NAME,
    StudyPlace,
    TuneError,
    database_error,
    folder_lock,
    open_storage,
)

if TYPE_CHECKING:
    import optuna

    from cogarch.scenario.model import Scenario

#: Version of the study's user attributes (bumped when their meaning changes). 2: the first
#: trial of a sampled study is the agent's defaults. 3: each trial draws with a sampler seeded
#: from the study's seed and its place in the sequence, and the budget counts completed trials.
#: 4: the budget counts a pruned trial's share of its runs too (the trials are format 3's).
FORMAT = 4
#: What each format changed, for the message that refuses an older one.
FORMAT_CHANGES = {
    2: "the defaults became the first trial",
    3: "each trial's sampler is seeded from --seed and its place in the sequence, and "
       "--trials counts completed trials",
    4: "--trials counts a pruned trial's share of its runs besides the completed trials",
}
#: Older formats whose trials this format draws, runs and prunes alike (only where a study
#: stops differs): opening one continues it, and marks it this format.
SAME_TRIALS = (3,)
#: First tuning seed; trial runs use ``TUNING_SEED_BASE + i`` for seed ``i``.
TUNING_SEED_BASE = 1001
#: Most tuning seeds a study may use.
MAX_TUNING_SEEDS = 100
#: Trials that always run to the end before the pruner may stop one.
PRUNER_STARTUP = 3
#: Intermediate values per run (every tenth of it).
REPORTS_PER_RUN = 10
#: Seconds between two looks at a shared study by a worker waiting for others' trials.
POLL_SECONDS = 1.0
#: Seconds a worker waits for the process that created a shared study to describe it.
INIT_WAIT_SECONDS = 30.0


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
    budget: int | None = None  # trials' worth of runs the study ends at (None: no check)
    points: int | None = None  # a grid's size

    def __call__(self, trial: optuna.Trial) -> float:
        import optuna

        from cogarch.run.callbacks import ReportEvery
        from cogarch.run.loop import run_spec
        from cogarch.run.spec import RunSpec

        self._check_turn(trial)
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

    def _check_turn(self, trial: optuna.Trial) -> None:
        """Refuse to run a trial the study no longer needs: another worker asked for one at the
        same moment, and the trials before this one complete the budget (or the grid)."""
        from optuna.trial import TrialState

        if self.budget is None:
            return
        storage = trial.study._storage
        whole = trial_steps(self.setup)
        ahead = sum(whole if t.state == TrialState.RUNNING else cost_steps(t, whole)
                    for t in storage.get_all_trials(trial.study._study_id, deepcopy=False)
                    if t.number < trial.number)  # a running trial may use all of its runs
        me = storage.get_trial(trial._trial_id)
        position = position_of(me)
        if ahead >= self.budget * whole or (self.points is not None and position is not None
                                            and position >= self.points):
            trial.set_user_attr("surplus", True)
            raise Surplus()


class WorkerError(TuneError):
    """A worker process or task failed for a reason other than bad input (exit 1)."""

    exit_status = 1


class Surplus(Exception):
    """A trial asked for when the trials before it already complete the study (it fails
    without running; the summary does not count it)."""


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


def sampler(dims: tuple[Dimension, ...], *, seed: int) -> optuna.samplers.BaseSampler:
    """The study's sampler: each trial drawn from its place in the sequence and ``seed``
    (TPE, or a small finite space's grid point by point; :mod:`cogarch.tuning.sampling`)."""
    return sequence_sampler(dims, seed=seed)


def _load(
    setup: TuneSetup, storage: optuna.storages.RDBStorage, name: str, *, prune: bool
) -> optuna.Study:
    """The study ``name`` in ``storage`` with the sampler and pruner of ``setup`` (no pruner
    when ``prune`` is False: every trial runs to its end)."""
    import optuna

    return optuna.load_study(
        storage=storage,
        study_name=name,
        sampler=sampler(setup.space(), seed=setup.seed),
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




def _create(storage: optuna.storages.RDBStorage, name: str) -> bool:
    """Create the study ``name``; False when it exists (another process may just have made it)."""
    import optuna
    from optuna.study import StudyDirection

    try:
        storage.create_new_study([StudyDirection.MINIMIZE], name)
    except optuna.exceptions.DuplicatedStudyError:
        return False
    return True


def open_study(setup: TuneSetup, place: StudyPlace | Path, *, prune: bool = True,
               create: bool = True) -> optuna.Study:
    """The study at ``place``: created if absent, else checked to be ``setup``'s own.

    ``create=False`` refuses to make a study that does not exist (a :class:`TuneError`).

    A new study's first trial is the agent's defaults (when they lie in the space), so the
    best trial is never worse than the defaults on the tuning seeds; only the process that
    created the study queues it, and its attributes are written last, so a worker that finds
    them also finds that trial.

    In the folder's own database (held under its lock), every trial left running is a killed
    command's: it fails, and a queued one (the defaults, a retry) is queued again; a sampled
    one's place is taken by the next trial, which draws the same parameters. In a shared
    storage a running trial may be another worker's: only those whose heartbeat stopped fail.
    """
    if isinstance(place, Path):  # a database file: the folder's own
        place = StudyPlace(place.parent)
    identity = setup.identity()
    storage = open_storage(place, on_stale=retry_stale)
    names = [s.study_name for s in storage.get_all_studies()]
    if not place.shared and names and place.name not in names:
        raise TuneError(
            f"{place.shown()}: holds no cogarch tune study (studies: {', '.join(names)}); "
            "give another --out"
        )
    if not create and place.name not in names:
        raise TuneError(f"{place.shown()}: no such study yet, so no best trial to write")
    created = place.name not in names and _create(storage, place.name)
    study = _load(setup, storage, place.name, prune=prune)
    if created:
        dims = setup.space()
        point = default_point(dims, setup.base_values())
        if point is not None and grid_of(dims) is None:  # a grid tries every point anyway
            study.enqueue_trial(point, user_attrs={"defaults": True})
        for key, value in identity.items():  # "format" first in the dict: write it last
            if key != "format":
                study.set_user_attr(key, value)
        study.set_user_attr("format", FORMAT)
    else:
        _check_identity(study, identity, place)
    if place.shared:
        fail_stale(study)
    else:
        _retry_running(study)
    return study


def _check_identity(study: optuna.Study, identity: dict[str, Any], place: StudyPlace) -> None:
    """Refuse a study of another setup, an older format, or one cogarch did not make."""
    again = "--study" if place.shared else "--out"
    found = study.user_attrs
    waited = 0.0
    while "format" not in found and place.shared and waited < INIT_WAIT_SECONDS:
        time.sleep(0.2)  # its creator is still describing it
        waited += 0.2
        found = study.user_attrs
    if "format" not in found:
        raise TuneError(
            f"{place.shown()}: a study without cogarch's attributes; give another {again}"
        )
    if found["format"] in SAME_TRIALS and _same(found, identity):
        study.set_user_attr("format", FORMAT)  # its trials are this format's: continue it
        study.set_user_attr("continued_from_format", found["format"])
        found = study.user_attrs
    if found["format"] != FORMAT:
        changes = "; ".join(f"{n}: {FORMAT_CHANGES[n]}" for n in sorted(FORMAT_CHANGES)
                            if isinstance(found["format"], int) and n > found["format"])
        raise TuneError(
            f"{place.shown()}: a study of format {found['format']!r}, and this cogarch "
            f"continues only format {' or '.join(map(str, (*SAME_TRIALS, FORMAT)))} "
            f"({changes or 'another meaning'}); give another "
            f"{again}, or remove the old study to start it again"
        )
    differ = [k for k in identity if found.get(k) != identity[k]]
    if differ:
        said = ", ".join(f"{k} {found.get(k)!r} (asked: {identity[k]!r})" for k in differ)
        raise TuneError(
            f"{place.shown()}: a study of another setup: {said}; give another {again}, or the "
            "same agent, scenario, --mode, --steps, --seeds and --seed"
        )


def _same(found: Mapping[str, Any], identity: Mapping[str, Any]) -> bool:
    return all(found.get(k) == v for k, v in identity.items() if k != "format")


def retry_stale(study: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
    """A trial that failed because its process died: queue it again when it was a queued one
    (the defaults, or a retry), whole. A sampled trial needs nothing: its place in the
    sequence is free again, and the next trial takes it and draws the same parameters."""
    fixed = trial.system_attrs.get("fixed_params")
    if fixed:
        attrs = {"retry_of": trial.number}
        if trial.user_attrs.get("defaults"):
            attrs["defaults"] = True
        study.enqueue_trial(dict(fixed), user_attrs=attrs)


def _retry_running(study: optuna.Study) -> None:
    """Fail every trial left running (the folder's study: its lock says no process runs it)."""
    import optuna
    from optuna.trial import TrialState

    storage = study._storage  # the public API has no way to fail another process's trial
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        try:
            storage.set_trial_state_values(t._trial_id, TrialState.FAIL)
        except optuna.exceptions.UpdateFinishedTrialError:
            continue
        retry_stale(study, storage.get_trial(t._trial_id))


def fail_stale(study: optuna.Study) -> None:
    """Fail the running trials of a shared study whose heartbeat stopped (their retries are
    queued by :func:`retry_stale`)."""
    import warnings

    import optuna

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        optuna.storages.fail_stale_trials(study)


@dataclass(frozen=True)
class Tally:
    """A study's trials by state (surplus trials, which never ran, are not counted), and the
    steps its finished trials ran (``used``) out of ``whole`` per trial."""

    completed: int
    pruned: int
    running: int
    used: int = 0  # steps run by the completed and pruned trials
    whole: int = 1  # steps of one trial run to its end (every tuning seed)

    @property
    def finished(self) -> int:
        return self.completed + self.pruned

    @property
    def runs(self) -> float:
        """The budget used, in trials' worth of runs (:func:`cost`)."""
        return self.used / self.whole


def trial_steps(setup: TuneSetup | Mapping[str, Any]) -> int:
    """Steps of one trial run to its end: the steps of a run times the tuning seeds (from a
    setup, or a study's user attributes)."""
    if isinstance(setup, TuneSetup):
        return setup.steps * len(setup.seeds)
    return int(setup["steps"]) * len(setup["seeds"])


def cost_steps(trial: optuna.trial.FrozenTrial, whole: int) -> int:
    """The steps of its runs a finished trial used: all ``whole`` when it completed, up to
    the step the pruner stopped it at when pruned (its last report), none otherwise."""
    name = trial.state.name
    if name == "COMPLETE":
        return whole
    if name == "PRUNED":
        return min(whole, max(trial.intermediate_values, default=0))
    return 0


def cost(trial: optuna.trial.FrozenTrial, whole: int) -> float:
    """A finished trial's share of the budget: 1 when it completed, the share of its runs'
    steps it ran when pruned (a trial of 5 runs pruned halfway through its third: 0.5)."""
    return cost_steps(trial, whole) / whole


def tally(study: optuna.Study) -> Tally:
    """Count the study's completed, pruned and running trials, and the budget they used."""
    from optuna.trial import TrialState

    trials = study.get_trials(deepcopy=False)
    states = [t.state for t in trials]
    attrs = study.user_attrs
    whole = trial_steps(attrs) if "steps" in attrs and "seeds" in attrs else 1
    return Tally(states.count(TrialState.COMPLETE), states.count(TrialState.PRUNED),
                 states.count(TrialState.RUNNING), sum(cost_steps(t, whole) for t in trials),
                 whole)


def finished(study: optuna.Study) -> float:
    """The budget the study has used, in trials' worth of runs (:func:`cost`)."""
    return tally(study).runs


def sequence(study: optuna.Study) -> list[optuna.trial.FrozenTrial]:
    """The study's completed and pruned trials in the order of their places in its sequence
    (the order one worker runs them in; the trial number breaks a tie of older studies)."""
    from optuna.trial import TrialState

    done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED))
    return sorted(done, key=lambda t: (position_of(t) if position_of(t) is not None
                                       else t.number, t.number))


def write_best(setup: TuneSetup, folder: Path, best: Best, *, name: str = "best.yaml") -> Path:
    """Write ``folder/NAME`` (``best.yaml``): the best parameters, and the study they came
    from; what ``--params`` takes."""
    from cogarch.agents import AgentSpec
    from cogarch.run.params import write_params

    path = folder / name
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
            "trials": best.completed,
            "pruned": best.pruned,
            "runs": round(best.runs, 4),
            "budget": "trials' worth of runs: a completed trial counts 1, a pruned one the "
                      "share of its runs it ran",
        },
    )
    return path


@dataclass(frozen=True)
class Best:
    """The study's best trial: its number, value and parameter overrides; the trials it was
    chosen from (``finished``: completed and pruned; ``completed``; ``pruned``) and the budget
    they used (``runs``, :func:`cost`)."""

    number: int
    value: float
    overrides: dict[str, Any]
    finished: int
    pruned: int
    completed: int
    runs: float = 0.0


def within(study: optuna.Study, budget: int | None = None) -> list[optuna.trial.FrozenTrial]:
    """The finished trials a study of ``budget`` runs, in its sequence: each trial starts while
    the trials before it used less than the budget (all of them when ``budget`` is None).

    A study continued with a larger ``--trials`` and read with a smaller one (or a format-3
    study, whose budget counted completed trials only) holds trials past the budget; leaving
    them out makes what a study finds a function of its seed and budget alone. A budget that
    is not a positive whole number is a :class:`TuneError`.
    """
    trials = sequence(study)
    if budget is None:
        return trials
    _check_budget(budget)
    whole = trial_steps(study.user_attrs)
    used, out = 0, []
    for t in trials:
        if used >= budget * whole:
            break
        out.append(t)
        used += cost_steps(t, whole)
    return out


def _check_budget(budget: object) -> None:
    """A :class:`TuneError` unless ``budget`` is a positive whole number of trials' worth."""
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise TuneError(f"budget {budget!r}: expected a positive number of trials' worth of "
                        "runs")


def _best(trials: Sequence[optuna.trial.FrozenTrial], whole: int) -> Best | None:
    """The best completed trial of ``trials`` (a tie to the earlier one), None if none."""
    done = [t for t in trials if t.value is not None and t.state.name == "COMPLETE"]
    if not done:
        return None
    best = min(done, key=lambda t: float(t.value))  # type: ignore[arg-type]  # first on a tie
    return Best(best.number, float(best.value),  # type: ignore[arg-type]
                dict(best.user_attrs["overrides"]), len(trials), len(trials) - len(done),
                len(done), sum(cost_steps(t, whole) for t in trials) / whole)


def best_of(study: optuna.Study, budget: int | None = None) -> Best | None:
    """The best completed trial of the trials a study of ``budget`` runs (:func:`within`;
    every trial when None); None when none completed. A tie goes to the earlier trial."""
    return _best(within(study, budget), trial_steps(study.user_attrs))


def best_after(study: optuna.Study, budgets: Sequence[int]) -> dict[int, Best]:
    """The best-so-far for each budget ``k`` of ``budgets``: the best completed trial of those
    a study of budget ``k`` runs (:func:`within`). A budget the study has not used up yet is
    left out (:func:`best_of` reads a study as far as it went); a tie goes to the earlier
    trial.

    What a budget curve is drawn from: the same study read at 8, 16, 32, ... runs is what
    studies of those budgets would have found (from the same seed, one worker).
    """
    for k in budgets:
        _check_budget(k)
    whole = trial_steps(study.user_attrs)
    used = tally(study).used
    out: dict[int, Best] = {}
    for k in budgets:
        if used < k * whole:
            continue
        best = _best(within(study, k), whole)
        if best is not None:
            out[k] = best
    return out


def read_study(folder: Path) -> optuna.Study:
    """The study of a ``cogarch tune`` folder (``folder/study.db``), opened to be read: no
    setup's sampler or pruner, nothing checked or changed. A folder without one is a
    :class:`TuneError`."""
    import optuna

    if not (folder / "study.db").is_file():
        raise TuneError(f"{folder}: no study here (a cogarch tune folder holds study.db)")
    return optuna.load_study(storage=open_storage(StudyPlace(folder)), study_name=STUDY_NAME)


def _folder(folder: Path) -> None:
    """Make the study's folder, or refuse a path that is not one (one line, exit 2)."""
    if os.path.lexists(folder) and not folder.is_dir():
        raise TuneError(f"{folder}: not a folder (a study's folder holds study.db and best.yaml)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise TuneError(f"{folder}: not a folder (a study's folder holds study.db and "
                        "best.yaml)") from None
    except NotADirectoryError:
        raise TuneError(f"{folder}: a parent of it is not a folder") from None


def run_study(
    setup: TuneSetup,
    folder: Path,
    *,
    trials: int,
    timeout: float | None = None,
    workers: int = 1,
    prune: bool = True,
    storage: str | None = None,
    study_name: str | None = None,
    dask_client: Any = None,
    run: bool = True,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None = None,
    on_open: Callable[[optuna.Study], None] | None = None,
) -> optuna.Study:
    """Run ``setup``'s study until its trials have used ``trials`` trials' worth of runs (a
    completed trial one, a pruned one its share: :func:`cost`; counting those of earlier
    processes and of other workers), every point of a grid has been tried, or ``timeout``
    seconds pass (checked between trials).

    The study lives in ``folder/study.db`` under the folder's lock, or, with ``storage`` (an
    Optuna RDB storage URL), in that database as ``study_name`` (default: the folder's name),
    where any number of processes may work it at once. ``workers`` > 1 runs that many trials
    at once, in processes of this machine, or with ``dask_client`` (a ``distributed`` client)
    as tasks on its cluster, each asking the storage for its next trial. ``run=False`` opens
    the study and runs nothing (to write ``best.yaml`` from it).

    With one worker the study is reproducible from its seed, interruptions included. With
    several, each trial still draws with the seed of its place in the sequence, and the first
    :data:`SAMPLER_STARTUP` draws (at random) and the defaults are those of one worker; the
    later ones depend on which trials had finished when they started, and whether the pruner
    stops a trial depends on which had completed, both matters of timing.
    """
    import optuna
    import sqlalchemy.exc

    dims = setup.space()
    if workers < 1:
        raise TuneError(f"--workers {workers}: expected at least 1")
    grid = grid_of(dims)
    points = None if grid is None else math.prod(len(v) for v in grid.values())
    optuna.logging.set_verbosity(optuna.logging.ERROR)  # a surplus trial's FAIL is no news
    place = _study_place(folder, storage=storage, study_name=study_name, run=run)
    lock = folder_lock(folder) if not place.shared else _no_lock()
    try:
        with lock:
            study = open_study(setup, place, prune=prune, create=run)
            if place.shared:  # made once the storage answered: a bad URL leaves nothing
                _folder(folder)
            if on_open is not None:
                on_open(study)
            deadline = None if timeout is None else time.time() + timeout
            if run and not _done(tally(study), trials, points):
                _work_trials(study, setup, place, dims=dims, points=points, trials=trials,
                             deadline=deadline, workers=workers, prune=prune,
                             dask_client=dask_client, on_trial=on_trial)
    except sqlalchemy.exc.SQLAlchemyError as exc:  # the server went away mid-study
        raise database_error(exc, place.shown(), _password(place)) from None
    return study


def _study_place(
    folder: Path, *, storage: str | None, study_name: str | None, run: bool
) -> StudyPlace:
    """Where the study lives: ``folder/study.db`` (the folder made here; to only read it, it
    must exist) or ``study_name`` in ``storage``."""
    place = StudyPlace(folder, storage, study_name or folder.name) if storage is not None \
        else StudyPlace(folder)
    if not run and not place.shared and not (folder / "study.db").exists():
        raise TuneError(f"{place.shown()}: no such study yet, so no best trial to write")
    if not place.shared:
        _folder(folder)
    return place


def _work_trials(
    study: optuna.Study,
    setup: TuneSetup,
    place: StudyPlace,
    *,
    dims: tuple[Dimension, ...],
    points: int | None,
    trials: int,
    deadline: float | None,
    workers: int,
    prune: bool,
    dask_client: Any,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None,
) -> None:
    """Run trials until the study is done: on a Dask cluster, in worker processes, or here."""
    if dask_client is not None:
        _run_on_dask(dask_client, setup, place, trials=trials, deadline=deadline,
                     workers=workers, prune=prune, study=study, on_trial=on_trial)
    elif workers > 1:
        _run_workers(setup, place, study, trials=trials, deadline=deadline,
                     workers=workers, prune=prune, on_trial=on_trial)
    else:
        work(study, Objective(setup, dims, setup.base_values(), trials, points),
             trials=trials, points=points, deadline=deadline, shared=place.shared,
             on_trial=on_trial)


def _password(place: StudyPlace) -> str | None:
    if place.url is None:
        return None
    try:
        from sqlalchemy.engine import make_url

        return make_url(place.url).password
    except Exception:
        return None


class _no_lock:
    """What a shared study holds instead of the folder's lock: nothing."""

    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


def _done(t: Tally, trials: int, points: int | None) -> bool:
    return t.used >= trials * t.whole or (points is not None and t.finished >= points)


def work(
    study: optuna.Study,
    objective: Objective,
    *,
    trials: int,
    points: int | None,
    deadline: float | None,
    shared: bool,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None = None,
    stop: Callable[[], bool] | None = None,
) -> None:
    """One worker: run trials while the study needs them; wait while the trials running
    elsewhere may complete it (one of them may be pruned, or its worker die); end when the
    budget or the grid is complete, at ``deadline``, or when ``stop`` says so."""
    import optuna
    from optuna.trial import TrialState

    def told(st: optuna.Study, trial: optuna.trial.FrozenTrial) -> None:
        if on_trial is not None and trial.state in (TrialState.COMPLETE, TrialState.PRUNED):
            on_trial(st, trial)

    while True:
        if (deadline is not None and time.time() >= deadline) or (stop is not None and stop()):
            return
        t = tally(study)
        if _done(t, trials, points):
            return
        # a running trial may use all of its runs: wait for it rather than start one more
        if (t.used + t.running * t.whole >= trials * t.whole
                or (points is not None and t.finished + t.running >= points)):
            time.sleep(POLL_SECONDS)
            if shared:
                fail_stale(study)
            continue
        try:
            study.optimize(objective, n_trials=1, catch=(Surplus,), callbacks=[told],
                           gc_after_trial=False)
        except (optuna.exceptions.UpdateFinishedTrialError, ValueError) as exc:
            # A queued trial (the defaults, a retry) that two workers popped at one moment
            # (SQLite cannot lock its row): the other one told its result, counted once.
            # Optuna says so with either error, by when it sees the trial finished.
            if isinstance(exc, ValueError) and not _told_elsewhere(exc):
                raise
            continue


def _told_elsewhere(exc: ValueError) -> bool:
    """Whether ``exc`` is Optuna refusing to tell a trial another worker already told."""
    return str(exc).startswith("Cannot tell a ") and str(exc).endswith(" trial.")


def _run_workers(
    setup: TuneSetup,
    place: StudyPlace,
    study: optuna.Study,
    *,
    trials: int,
    deadline: float | None,
    workers: int,
    prune: bool,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None,
) -> None:
    """Run the study's remaining trials in ``workers`` processes; report each finished trial."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    procs = [ctx.Process(target=_worker, args=(setup, place, trials, deadline, prune),
                         daemon=True) for _ in range(workers)]
    try:
        for p in procs:
            p.start()
        _follow(study, on_trial, lambda: any(p.is_alive() for p in procs))
    finally:
        for p in procs:  # a stop request (Ctrl-C) stops the workers with the command
            if p.is_alive():
                p.terminate()
            p.join()
    failed = [p.exitcode for p in procs if p.exitcode != 0]
    if failed:
        raise WorkerError(f"{len(failed)} of {workers} tuning workers failed (exit {failed}); "
                          "the trials they finished are kept: rerun the command to continue")


def _follow(
    study: optuna.Study,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None,
    busy: Callable[[], bool],
) -> None:
    """Report each trial that finishes (in the storage) while ``busy()`` holds."""
    from optuna.trial import TrialState

    ended = (TrialState.COMPLETE, TrialState.PRUNED)
    seen = {t.number for t in study.get_trials(deepcopy=False) if t.state in ended}
    while True:
        alive = busy()
        for t in study.get_trials(deepcopy=False):
            if t.number not in seen and t.state in ended:
                seen.add(t.number)
                if on_trial is not None:
                    on_trial(study, t)
        if not alive:
            return
        time.sleep(0.2)


def _run_on_dask(
    client: Any,
    setup: TuneSetup,
    place: StudyPlace,
    *,
    trials: int,
    deadline: float | None,
    workers: int,
    prune: bool,
    study: optuna.Study,
    on_trial: Callable[[optuna.Study, optuna.trial.FrozenTrial], None] | None,
) -> None:
    """Run ``workers`` workers as tasks on a Dask cluster, each working the study in
    ``place`` (which the cluster's workers must reach); report each finished trial.

    A stop (Ctrl-C, an error) sets a Dask event the workers check between trials, and cancels
    their tasks; a trial running then ends as failed, or, where the task cannot be
    interrupted, runs to its end and is counted.
    """
    import uuid

    from distributed import Event

    token = uuid.uuid4().hex
    stop = Event(f"cogarch-tune-stop-{token}", client=client)
    futures = [client.submit(_dask_worker, setup, place, trials, deadline, prune,
                             f"cogarch-tune-stop-{token}", pure=False,
                             key=f"cogarch-tune-{token}-{i}") for i in range(workers)]
    try:
        _follow(study, on_trial, lambda: not all(f.done() for f in futures))
        for f in futures:
            try:
                f.result()
            except TuneError:  # bad input seen by a worker: one line, exit 2
                raise
            except Exception as exc:
                raise WorkerError(
                    f"a tuning worker on the Dask cluster failed ({type(exc).__name__}: "
                    f"{str(exc)[:200]}); the trials it finished are kept: rerun the command "
                    "to continue"
                ) from None
    finally:
        stop.set()
        client.cancel([f for f in futures if not f.done()])


def _dask_worker(setup: TuneSetup, place: StudyPlace, trials: int, deadline: float | None,
                 prune: bool, stop_name: str) -> int:
    """One worker on a Dask cluster: work the study until it is complete, the deadline, or
    the command's stop event; return the trials this worker completed."""
    import optuna
    from distributed import Event

    optuna.logging.set_verbosity(optuna.logging.ERROR)
    stop = Event(stop_name)
    study = _load(setup, open_storage(place, on_stale=retry_stale), place.name, prune=prune)
    before = tally(study).completed
    work(study, _objective(setup, trials), trials=trials, points=_points(setup),
         deadline=deadline, shared=place.shared, stop=stop.is_set)
    return tally(study).completed - before


def _points(setup: TuneSetup) -> int | None:
    grid = grid_of(setup.space())
    return None if grid is None else math.prod(len(v) for v in grid.values())


def _objective(setup: TuneSetup, trials: int) -> Objective:
    return Objective(setup, setup.space(), setup.base_values(), trials, _points(setup))


K = TypeVar("K")
R = TypeVar("R")


def studies_in_processes(
    calls: Mapping[K, tuple[Callable[..., R], tuple[Any, ...]]], *, workers: int,
    backend: Any = None,
) -> Iterator[tuple[K, R]]:
    """Run each ``(function, args)`` of ``calls`` in a spawned process of its own, at most
    ``workers`` at once, or, when ``backend`` is a Dask backend (``name == "dask"``), as a task
    each on its cluster; yield ``(key, result)`` as each ends.

    For whole studies, one per process or task: a study's trials run one after another there,
    so each stays reproducible from its seed, whichever machine ran it. On a cluster whose
    workers do not share this machine's disk, the studies need a shared storage, and the files
    they write in their folders (``best.yaml``) are written where they ran.
    """
    import concurrent.futures
    import multiprocessing

    if getattr(backend, "name", None) == "dask":
        from distributed import as_completed

        with backend:
            client = backend.client
            futures = {client.submit(fn, *args, pure=False): key
                       for key, (fn, args) in calls.items()}
            try:
                for fut, result in as_completed(list(futures), with_results=True):
                    yield futures[fut], result
            finally:
                client.cancel([f for f in futures if not f.done()])
        return
    ctx = multiprocessing.get_context("spawn")
    pool = concurrent.futures.ProcessPoolExecutor(
        max(1, min(workers, len(calls))), mp_context=ctx, initializer=_study_process_start
    )
    try:
        futures = {pool.submit(fn, *args): key for key, (fn, args) in calls.items()}
        for fut in concurrent.futures.as_completed(futures):
            yield futures[fut], fut.result()
    except BaseException:
        # Stopped (a signal, Ctrl-C, a failed study, the caller gone): end the studies in
        # flight now instead of waiting for them to finish (seconds to hours); a rerun
        # continues each from its database, as after any stop (issue 32: reproduce took 3 s
        # to exit on a signal). The pool keeps its processes in a private mapping, which the
        # sweep's LocalBackend ends the same way.
        for process in list(getattr(pool, "_processes", {}).values()):
            if process.is_alive():
                process.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _study_process_start() -> None:
    """In a study's process: Ctrl-C (SIGINT to the whole process group) is the parent's to
    handle, which ends the process itself (no traceback of an interrupted study); and the
    process dies with the parent."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()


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


def _worker(setup: TuneSetup, place: StudyPlace, trials: int, deadline: float | None,
            prune: bool = True) -> None:
    """One worker process of this machine: work the study until it is complete or the
    deadline, or until the command that started it ends."""
    import optuna

    _die_with_parent()
    parent = os.getppid()
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    study = _load(setup, open_storage(place, on_stale=retry_stale), place.name, prune=prune)
    work(study, _objective(setup, trials), trials=trials, points=_points(setup),
         deadline=deadline, shared=place.shared, stop=lambda: os.getppid() != parent)


__all__ = [
    "Best",
    "FORMAT",
    "MAX_GRID",
    "Objective",
    "SAMPLER_STARTUP",
    "STUDY_NAME",
    "StudyPlace",
    "Surplus",
    "TUNING_SEED_BASE",
    "Tally",
    "TuneError",
    "TuneSetup",
    "best_after",
    "best_of",
    "cost",
    "cost_steps",
    "default_point",
    "finished",
    "grid_of",
    "open_study",
    "overrides_of",
    "pruner",
    "read_study",
    "retry_stale",
    "run_study",
    "sampler",
    "sequence",
    "studies_in_processes",
    "suggest",
    "tally",
    "trial_steps",
    "tuning_seeds",
    "within",
    "work",
    "write_best",
]
