"""The reproduction as a fair contest: every learner tuned with one budget, then evaluated.

At each size of :attr:`TuneBudget.levels`, every learner (both ML presets, the tabular and
TD-FALCON RL agents, the oracle) gets one ``cogarch tune`` study with the same budget: the same
number of trials, each run on the same tuning seeds (``1001, 1002, ...``, never an evaluation
seed) for the chain's own number of steps in graded worlds, pruned by the same rule. The best
parameters of each study then run on the reproduction's evaluation seeds, graded worlds, so a
tuned row and a default row are paired seed by seed.

The deep agents (DQN, PPO) get a smaller budget, stated beside the other (a trial costs them
half a minute to minutes, so the full budget at every size would cost hours): by default 4
trials on 1 tuning seed at 6 and 10 levels, and their defaults elsewhere. Every row of the
tables says which budget it had. Each study lives in ``tune/AGENT-paper-N/study.db`` under
the work folder (resumable; ``optuna-dashboard`` opens it) beside its ``best.yaml`` (``cogarch
run --params`` takes it); the evaluation runs are one resumable sweep in ``tuned/``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.experiments import aggregate
from cogarch.experiments.backends import Backend
from cogarch.experiments.sweep import OnResult, run_sweep
from cogarch.experiments.tasks import derive_seeds
from cogarch.paper.floors import backend_workers, mean_sd
from cogarch.tuning.study import studies_in_processes
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario

#: Sizes tuned by default: every chain of the reproduction (the six studies of a size cost a
#: few CPU minutes, most of it TD-FALCON's; results.md's contest table gives each).
TUNE_LEVELS = (6, 10, 14, 18)
#: The budget of every learner at every size: trials, each on this many tuning seeds.
TUNE_TRIALS = 12
TUNE_SEEDS = 3
#: The deep learners' smaller budget, and where they get it.
DEEP_LEVELS = (6, 10)
DEEP_TRIALS = 4
DEEP_SEEDS = 1
#: The tabular learners, and the sizes where their studies may get a longer budget (issue 28:
#: their budget curves run to a budget of 128 at 6 and 10 levels; a trial costs seconds).
TABULAR = ("q", "dyna")
TABULAR_LEVELS = (6, 10)
#: Sub-folders of the reproduction's work folder: the studies, and the tuned runs' sweep.
STUDIES_DIR = "tune"
TUNED_DIR = "tuned"
#: The deep learners: tuned with the deep budget only (their trials cost minutes each).
DEEP = ("dqn", "ppo")


def tuned_agents(ml_agents: Sequence[str], rl_agents: Sequence[str]) -> tuple[str, ...]:
    """Who is tuned: both ML presets, each RL agent at its default preset (a preset is a
    starting point, and tuning searches the same space from any), and the oracle."""
    rl = [a for a in rl_agents if "@" not in a]
    return tuple(dict.fromkeys((*ml_agents, *rl, "oracle")))


@dataclass(frozen=True)
class TuneBudget:
    """What the contest tunes and with how much: one budget for every learner, a smaller one,
    stated apart, for the deep learners, and optionally a longer one, stated apart, for the
    tabular learners at :data:`TABULAR_LEVELS` (``tabular_trials``; 0: the common budget)."""

    levels: tuple[int, ...] = TUNE_LEVELS
    trials: int = TUNE_TRIALS
    seeds: int = TUNE_SEEDS
    deep_levels: tuple[int, ...] = DEEP_LEVELS
    deep_trials: int = DEEP_TRIALS
    deep_seeds: int = DEEP_SEEDS
    tabular_trials: int = 0

    def trials_at(self, agent: str, levels: int) -> int:
        """The budget of ``agent``'s study at ``levels`` (trials' worth of runs)."""
        if (self.tabular_trials and agent.split("@")[0] in TABULAR
                and levels in TABULAR_LEVELS):
            return self.tabular_trials
        return self.of(agent)[1]

    def of(self, agent: str) -> tuple[tuple[int, ...], int, int]:
        """(sizes, trials, seeds) of ``agent``'s budget."""
        if agent.split("@")[0] in DEEP:
            return (self.deep_levels if self.deep_trials else ()), self.deep_trials, self.deep_seeds
        return self.levels, self.trials, self.seeds

    def jobs(self, agents: Sequence[str], levels: Sequence[int]) -> list[tuple[str, int]]:
        """Every (agent, size) to tune, sizes ascending, agents in the given order."""
        want = {a: self.of(a)[0] for a in agents}
        sizes = sorted({n for a in agents for n in want[a] if n in levels})
        return [(a, n) for n in sizes for a in agents if n in want[a]]


@dataclass(frozen=True)
class Study:
    """One finished study: who, where, its best parameters and what it cost."""

    agent: str
    levels: int
    folder: Path
    seeds: int  # tuning seeds per trial
    overrides: dict[str, Any]
    value: float  # the best trial's mean tail pain on the tuning seeds
    trials: int  # completed and pruned
    pruned: int
    cpu_seconds: float  # the trials' run time summed (one process each)
    #: Today's defaults' mean tail pain on the tuning seeds (None: the study never tried its
    #: defaults); what "best RL at defaults" is chosen by. Read from the study's defaults
    #: trial, or measured anew where the defaults moved since (``tuning.defaults``).
    default_value: float | None = None
    #: The overrides of its best completed trials on the tuning seeds, best first (the first is
    #: ``overrides``; up to :data:`BEST_SETS`): what a calibration cell's range is taken over.
    best_sets: tuple[dict[str, Any], ...] = ()


#: Parameter sets a study keeps for ranges over its best trials (the calibration grid's).
BEST_SETS = 3


def best_sets(study: Any, best_number: int, best: dict[str, Any],
              k: int = BEST_SETS, *, budget: int | None = None) -> tuple[dict[str, Any], ...]:
    """The overrides of ``study``'s ``k`` best completed trials (of those a study of
    ``budget`` runs), best first: ``best`` (trial ``best_number``, the study's best) then the
    others by tuning-seed value, a tie to the earlier trial."""
    from cogarch.paper.budget import completed_trials

    others = sorted((t for t in completed_trials(study, budget) if t.number != best_number),
                    key=lambda t: (float(t.value or 0.0), t.number))
    return (dict(best), *(dict(t.user_attrs["overrides"]) for t in others[: k - 1]))


@dataclass(frozen=True)
class Contest:
    """The studies and the evaluation runs of their best parameters."""

    budget: TuneBudget
    steps: dict[int, int]  # levels -> steps per run of the studies
    studies: dict[tuple[str, int], Study]
    runs: dict[tuple[str, int], list[Record]] = field(default_factory=dict)
    ran: int = 0
    skipped: int = 0

    def records(self, agent: str, levels: int) -> list[Record]:
        return self.runs.get((agent, levels), [])

    def parameter_sets(self) -> dict[tuple[str, int], tuple[dict[str, Any], ...]]:
        """Per (agent, size): its study's best parameter sets, best first (its best alone
        where the study kept no others)."""
        return {key: s.best_sets or (dict(s.overrides),) for key, s in self.studies.items()}


def sampler_seed(agent: str, levels: int) -> int:
    """The sampler seed of ``agent``'s study at ``levels``: one of its own per learner and size
    (CRC-32 of ``AGENT@paper-N``), so two studies never draw the same first points, as they
    did when every study was seeded 0 (issue 28)."""
    import zlib

    return zlib.crc32(f"{agent}@paper-{levels}".encode()) & 0x7FFFFFFF


def study_folder(work_dir: Path, agent: str, levels: int) -> Path:
    return work_dir / STUDIES_DIR / f"{agent.replace('@', '_')}-paper-{levels}"


def _one_study(agent: str, levels: int, steps: int | None, seeds: int, trials: int,
               folder: str, storage: str | None = None) -> Study:
    """Run (or continue) one study to ``trials`` and summarise it (in a worker process)."""
    from cogarch.tuning.defaults import defaults_value
    from cogarch.tuning.study import (
        TuneSetup,
        best_of,
        run_study,
        tuning_seeds,
        within,
        write_best,
    )

    scenario = chain_scenario(levels)
    setup = TuneSetup(agent, scenario, mode="graded",
                      steps=steps if steps is not None else scenario.steps,
                      seeds=tuple(tuning_seeds(seeds)), seed=sampler_seed(agent, levels))
    study = run_study(setup, Path(folder), trials=trials, storage=storage,
                      study_name=f"reproduce-{Path(folder).name}")
    best = best_of(study, trials)  # a study continued past this budget is read up to it
    if best is None:
        raise RuntimeError(f"{folder}: no trial of the study completed")
    write_best(setup, Path(folder), best)  # what `cogarch run --params` takes
    ended = within(study, trials)
    cpu = sum((t.datetime_complete - t.datetime_start).total_seconds() for t in ended
              if t.datetime_complete is not None and t.datetime_start is not None)
    return Study(agent, levels, Path(folder), seeds, best.overrides, best.value, best.finished,
                 best.pruned, cpu, defaults_value(study, setup),
                 best_sets(study, best.number, best.overrides, budget=trials))


def run_contest(
    budget: TuneBudget,
    agents: Sequence[str],
    *,
    levels: Sequence[int],
    seeds: int,
    base_seed: int,
    steps: int | None,
    work_dir: Path,
    backend: Backend,
    on_result: OnResult | None = None,
    on_study: Callable[[Study], None] | None = None,
    storage: str | None = None,
) -> Contest:
    """Every study of ``budget`` at the sizes both it and ``levels`` hold (two at a time on
    ``backend``'s local process count, each reproducible from its seed), then the best
    parameters on the evaluation seeds in graded worlds (one resumable sweep)."""
    jobs = budget.jobs(agents, levels)
    sizes = sorted({n for _, n in jobs})
    calls = {(a, n): (_one_study, (a, n, steps, budget.of(a)[2], budget.trials_at(a, n),
                                   str(study_folder(work_dir, a, n)), storage))
             for a, n in jobs}
    studies: dict[tuple[str, int], Study] = {}
    for key, study in studies_in_processes(calls, workers=backend_workers(backend),
                                           backend=backend):
        studies[key] = study
        if on_study is not None:
            on_study(study)
    studies = {key: studies[key] for key in jobs}  # plan order, not the order they ended in
    eval_seeds = derive_seeds(base_seed, seeds)
    labelled: list[tuple[tuple[str, int], RunSpec]] = []
    for a, n in jobs:
        sc = chain_scenario(n)
        for i, seed in enumerate(eval_seeds):
            labelled.append(((a, n), RunSpec.build(sc, agent=a, mode="graded", seed_index=i,
                                                   seed=seed, steps=steps,
                                                   overrides=studies[(a, n)].overrides)))
    out = run_sweep([t for _, t in labelled], backend=backend, out_dir=work_dir / TUNED_DIR,
                    on_result=on_result, replan=True)
    runs: dict[tuple[str, int], list[Record]] = {}
    for (key, _), record in zip(labelled, out.records, strict=True):
        runs.setdefault(key, []).append(record)
    study_steps = {n: steps if steps is not None else chain_scenario(n).steps for n in sizes}
    return Contest(budget, study_steps, studies, runs, ran=out.ran, skipped=out.skipped)


# ---------------------------------------------------------------------------------------------
# Tables and sentences
# ---------------------------------------------------------------------------------------------


def _tail(records: Sequence[Record]) -> str:
    return mean_sd([r["tail_pain"] for r in records])


def _mean_tail(records: Sequence[Record]) -> float:
    return float(np.mean([r["tail_pain"] for r in records])) if records else float("nan")


def _params_text(overrides: dict[str, Any]) -> str:
    def show(v: Any) -> str:
        if isinstance(v, float):
            return f"{v:.3g}"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(show(x) for x in v) + "]"
        return str(v)

    return ", ".join(f"`{k}={show(v)}`" for k, v in sorted(overrides.items())) or "-"


def _ratio(a: Sequence[Record], b: Sequence[Record]) -> float:
    """Geometric mean over paired seeds of a's tail pain over b's."""
    return aggregate.geometric_mean(aggregate.tail_ratios(a, b)) if a and b else float("nan")


def _default(records: Sequence[Record], agent: str, levels: int) -> list[Record]:
    return aggregate.select(records, scenario=f"paper-{levels}", agent=agent, mode="graded")


CONTEST_HEADER = (
    "levels", "learner", "defaults: tail pain", "tuned: tail pain", "tuned / defaults",
    "tuned parameters", "trials x seeds (pruned)", "study CPU min",
)


def contest_rows(contest: Contest, records: Sequence[Record],
                 label: Callable[[str], str]) -> list[list[str]]:
    """One row per (size, tuned learner): its default and tuned tail pain on the evaluation
    seeds, their paired ratio, the parameters the study chose and what the study cost."""
    rows = []
    for (agent, n), study in sorted(contest.studies.items(), key=lambda kv: kv[0][1]):
        tuned = contest.records(agent, n)
        default = _default(records, agent, n)
        r = _ratio(tuned, default)
        rows.append([
            str(n), label(agent), _tail(default), _tail(tuned),
            "-" if not np.isfinite(r) else f"{r:.3g}", _params_text(study.overrides),
            f"{study.trials} x {study.seeds} ({study.pruned})", f"{study.cpu_seconds / 60:.1f}",
        ])
    return rows


@dataclass(frozen=True)
class Verdict:
    """At one size: the best RL agent at defaults and after tuning, and their ratios to ML."""

    levels: int
    default_rl: str
    default_ratios: tuple[float, float]  # best default RL over default ML paper, ML extended
    tuned_rl: str
    tuned_tail: float  # its mean tail pain on the evaluation seeds (reported, not ranked)
    tuned_ratios: tuple[float, float]  # best tuned RL over tuned ML paper, ML extended
    #: Per seed: the best tuned RL agent's tail pain over tuned ML paper's.
    paired: tuple[float, ...] = ()


def verdicts(contest: Contest, records: Sequence[Record], *, ml_agents: Sequence[str],
             rl_agents: Sequence[str], label: Callable[[str], str]) -> list[Verdict]:
    """The best RL agent at each tuned size, at its defaults and after tuning, each chosen by
    its mean tail pain on the **tuning seeds**; the evaluation seeds only report.

    After tuning, the candidates are the RL agents with a study at that size, ranked by their
    best trial's value; at defaults, the same agents ranked by their defaults' trial (a study's
    first trial). A learner never run on the tuning seeds at a size (a deep agent left at its
    defaults there) cannot be chosen: choosing it by the evaluation seeds would let the seeds
    that report the result pick the winner. A size where no candidate has such a value gives
    no verdict (and no default verdict: ``-``, NaN ratios, when no defaults' trial completed).
    """
    out = []
    for n in sorted({n for _, n in contest.studies}):
        ml_default = [_default(records, a, n) for a in ml_agents]
        ml_tuned = [contest.records(a, n) for a in ml_agents]
        studied = [(a, contest.studies[(a, n)]) for a in rl_agents if (a, n) in contest.studies]
        tuned = [(a, st.value) for a, st in studied if contest.records(a, n)]
        at_defaults = [(a, v) for a, st in studied
                       if (v := st.default_value) is not None and _default(records, a, n)]
        if not tuned or not all(ml_default) or not all(ml_tuned):
            continue
        t_agent = min(tuned, key=lambda x: (x[1], x[0]))[0]
        t_rs = contest.records(t_agent, n)
        if at_defaults:
            d_agent = min(at_defaults, key=lambda x: (x[1], x[0]))[0]
            d_rs = _default(records, d_agent, n)
            d_name = label(d_agent)
            d_ratios = (_ratio(d_rs, ml_default[0]), _ratio(d_rs, ml_default[1]))
        else:
            d_name, d_ratios = "-", (float("nan"), float("nan"))
        out.append(Verdict(
            n, d_name, d_ratios,
            f"{label(t_agent)} (tuned)", _mean_tail(t_rs),
            (_ratio(t_rs, ml_tuned[0]), _ratio(t_rs, ml_tuned[1])),
            tuple(aggregate.tail_ratios(t_rs, ml_tuned[0])),
        ))
    return out


VERDICT_HEADER = (
    "levels", "best RL, defaults", "its / ML paper", "its / ML extended",
    "best RL, tuned", "its / tuned ML paper", "its / tuned ML extended", "paper's ratio",
)


def verdict_rows(vs: Sequence[Verdict], paper_ratio: Callable[[int], str]) -> list[list[str]]:
    def r(x: float) -> str:
        return "-" if not np.isfinite(x) else f"{x:.3g}"

    return [[str(v.levels), v.default_rl, r(v.default_ratios[0]), r(v.default_ratios[1]),
             v.tuned_rl, r(v.tuned_ratios[0]), r(v.tuned_ratios[1]), paper_ratio(v.levels)]
            for v in vs]


def contest_sentences(vs: Sequence[Verdict], budget: TuneBudget) -> list[str]:
    """What the contest shows, from its numbers: per size the best tuned RL agent against both
    tuned ML presets, whether ML stays ahead, and whether the gap grows with the size."""
    if not vs:
        return []
    sizes = ", ".join(str(v.levels) for v in vs)
    per = "; ".join(
        f"at {v.levels} levels {v.tuned_rl}, {v.tuned_ratios[0]:.3g} x tuned ML paper and "
        f"{v.tuned_ratios[1]:.3g} x tuned ML extended (at defaults the best RL agent, "
        f"{v.default_rl}, was {v.default_ratios[0]:.3g} x ML paper)"
        for v in vs
    )
    out = [
        f"With every learner tuned by the same budget ({budget.trials} trials x "
        f"{budget.seeds} tuning seed{'s' if budget.seeds != 1 else ''} x the chain's steps, "
        f"graded worlds; the deep agents with {deep_budget(budget)}{tabular_budget(budget)}) "
        f"at {sizes} levels, the "
        f"best RL agent by mean tail pain is: {per}."
    ]
    behind = [v.levels for v in vs if not v.tuned_ratios[0] > 1.0]
    split = [v for v in vs if v.tuned_ratios[0] > 1.0 and any(r <= 1.0 for r in v.paired)]
    if behind:
        out.append(
            "Against tuned ML paper the paper's claim does not survive tuning at "
            f"{', '.join(map(str, behind))} levels: the best tuned RL agent's tail pain is at "
            "or below ML's there (geometric mean over the paired seeds)."
        )
    elif split:
        out.append(
            "Tuned ML paper's tail pain is below the best tuned RL agent's at every tuned size "
            "by the geometric mean over seeds, but not on every seed: "
            + "; ".join(
                f"at {v.levels} levels the best tuned RL agent is at or below it on "
                f"{sum(r <= 1.0 for r in v.paired)} of {len(v.paired)} seeds (paired ratios "
                f"{min(v.paired):.3g}-{max(v.paired):.3g})"
                for v in split
            )
            + ", so there the seeds do not settle the first half of the paper's claim."
        )
    else:
        out.append(
            "Tuned ML paper's tail pain stays below the best tuned RL agent's at every tuned "
            "size and on every seed, so the first half of the paper's claim survives the tuning."
        )
    if len(vs) > 1:
        lo, hi = vs[0], vs[-1]
        for i, name in ((0, "ML paper"), (1, "ML extended")):
            grows = hi.tuned_ratios[i] > lo.tuned_ratios[i]
            out.append(
                f"The best tuned RL / tuned {name} ratio "
                f"{'grows' if grows else 'does not grow'} from {lo.levels} to {hi.levels} "
                f"levels ({lo.tuned_ratios[i]:.3g} to {hi.tuned_ratios[i]:.3g})."
            )
    return out


def tabular_budget(budget: TuneBudget) -> str:
    """The tabular learners' longer budget as the contest's sentence states it (or nothing)."""
    if not budget.tabular_trials or budget.tabular_trials == budget.trials:
        return ""
    sizes = " and ".join(str(n) for n in TABULAR_LEVELS if n in budget.levels)
    if not sizes:
        return ""
    return (f"; Q and Dyna-Q with {budget.tabular_trials} trials at {sizes} levels, whose "
            "trials cost seconds")


def deep_budget(budget: TuneBudget) -> str:
    """The deep learners' budget in words."""
    if not budget.deep_levels or budget.deep_trials == 0:
        return "their defaults at every size"
    return (f"{budget.deep_trials} trials x {budget.deep_seeds} tuning seed"
            f"{'s' if budget.deep_seeds != 1 else ''} at "
            f"{', '.join(map(str, budget.deep_levels))} levels and their defaults elsewhere")


def evaluation_runs(budget: TuneBudget, agents: Sequence[str], *, levels: Sequence[int],
                    seeds: int) -> int:
    """Runs of the tuned parameters on the evaluation seeds (what the progress bar counts)."""
    return len(budget.jobs(agents, levels)) * seeds


__all__ = [
    "CONTEST_HEADER",
    "VERDICT_HEADER",
    "Contest",
    "Verdict",
    "contest_rows",
    "contest_sentences",
    "verdict_rows",
    "verdicts",
    "Study",
    "DEEP",
    "TUNE_LEVELS",
    "deep_budget",
    "TUNE_SEEDS",
    "TUNE_TRIALS",
    "TuneBudget",
    "evaluation_runs",
    "run_contest",
    "sampler_seed",
    "study_folder",
    "tuned_agents",
]
