"""Budget curves and experience curves: how far a learner's result moves with more search, and
with more experience.

- **Budget curve** (:func:`curve`): a study's best-so-far after ``k`` trials' worth of runs,
  for each ``k`` of :data:`BUDGETS` the study used up: the trials a study of budget ``k`` runs,
  in its sequence, a completed trial counting 1 and a pruned one the share of its runs it ran
  (:func:`cogarch.tuning.study.cost`; so the budget is what the search spent, whichever
  learner the pruner stops more often). Each point's parameters then run on the evaluation
  seeds (:func:`curve_plan`), so the curve reports what the search bought, on seeds it never
  saw.
- **Saturation** (:func:`saturation`): a curve has flattened when its last doubling of the
  budget improves the tuning-seed objective by under :data:`SATURATED` (5 %); a verdict from a
  learner still improving is provisional.
- **Experience curve** (:func:`experience_plan`): the same parameters run for ``m`` times the
  chain's steps (graded worlds, the stages at the steps they always appear at: a longer run
  only adds steps after the last stage), tail pain per multiple, and the first multiple at which
  an RL learner's tail reaches ML's at 1x (:func:`steps_to_reach`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.run.params import overrides_key
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario

if TYPE_CHECKING:
    import optuna

#: Budgets (trials' worth of runs) at which a study's best-so-far is read (128: the tabular
#: learners at 6 and 10 levels).
BUDGETS = (8, 16, 32, 64, 128)
#: A last doubling that improves the tuning-seed objective by less than this share: flattened.
SATURATED = 0.05
#: Multiples of a chain's steps the experience curves run (64 only at :data:`LONG_LEVELS`).
MULTIPLES = (1, 4, 16)
LONG_MULTIPLE = 64
LONG_LEVELS = (6, 10)


@dataclass(frozen=True)
class Point:
    """A study's best-so-far at a budget of ``budget`` trials' worth of runs, chosen from
    ``completed`` completed trials (and the pruned ones among them)."""

    budget: int
    trial: int  # the best trial's number
    value: float  # its mean tail pain on the tuning seeds
    overrides: dict[str, Any]
    completed: int = 0
    pruned: int = 0


def completed_trials(study: optuna.Study,
                     budget: int | None = None) -> list[optuna.trial.FrozenTrial]:
    """The study's completed trials in the order of their numbers; with ``budget``, of those a
    study of that budget runs (:func:`cogarch.tuning.study.within`)."""
    from cogarch.tuning.study import within

    return sorted((t for t in within(study, budget) if t.state.name == "COMPLETE"),
                  key=lambda t: t.number)


def curve(study: optuna.Study, budgets: Sequence[int] = BUDGETS) -> list[Point]:
    """Best-so-far at each budget the study used up, budgets ascending: the best completed
    trial of those a study of that budget runs (:func:`cogarch.tuning.study.best_after`; a tie
    goes to the earlier trial)."""
    from cogarch.tuning.study import best_after

    found = best_after(study, sorted(set(budgets)))
    return [Point(k, b.number, b.value, b.overrides, b.completed, b.pruned)
            for k, b in found.items()]


def load_curve(folder: Path, budgets: Sequence[int] = BUDGETS) -> list[Point]:
    """:func:`curve` of the study in ``folder/study.db`` (a ``cogarch tune`` folder)."""
    from cogarch.tuning.study import read_study

    return curve(read_study(folder), budgets)


@dataclass(frozen=True)
class ChainStudy:
    """A study of a graded ``paper-N`` chain, as the contest's tools read one."""

    agent: str
    levels: int
    steps: int
    seeds: tuple[int, ...]  # the tuning seeds
    attrs: dict[str, Any]  # every user attribute of the study
    study: optuna.Study


def read_chain_study(folder: Path) -> ChainStudy:
    """The study in ``folder`` (:func:`cogarch.tuning.study.read_study`), refused (a
    :class:`~cogarch.tuning.study.TuneError`) unless it is of a graded ``paper-N`` chain."""
    from cogarch.tuning.study import TuneError, read_study

    study = read_study(folder)
    attrs = dict(study.user_attrs)
    scenario = str(attrs.get("scenario"))
    if not scenario.startswith("paper-") or attrs.get("mode") != "graded":
        raise TuneError(f"{folder}: a study of {scenario} ({attrs.get('mode')}); expected a "
                        "graded paper-N chain")
    return ChainStudy(str(attrs["agent"]), int(scenario.removeprefix("paper-")),
                      int(attrs["steps"]), tuple(int(s) for s in attrs["seeds"]), attrs, study)


@dataclass(frozen=True)
class Saturation:
    """A curve's last doubling: from a budget of ``before`` to ``after`` trials' worth of
    runs."""

    before: int
    after: int
    gain: float  # relative improvement of the tuning-seed objective, (v_before - v_after) / v

    @property
    def flat(self) -> bool:
        return self.gain < SATURATED


def saturation(points: Sequence[Point]) -> Saturation | None:
    """The last doubling of ``points`` (the largest budget and the one half of it), or None
    when the curve has no such pair."""
    by_k = {p.budget: p for p in points}
    for p in sorted(points, key=lambda p: -p.budget):
        half = by_k.get(p.budget // 2) if p.budget % 2 == 0 else None
        if half is not None:
            gain = (half.value - p.value) / half.value if half.value > 0 else 0.0
            return Saturation(half.budget, p.budget, gain)
    return None


def curve_plan(
    curves: Mapping[tuple[str, int], Sequence[Point]], *, seeds: Sequence[int],
    steps: int | None = None,
) -> list[RunSpec]:
    """Every distinct best-so-far parameter set of ``curves`` on ``seeds``, graded chains (a
    trial best at several budgets runs once)."""
    out: dict[str, RunSpec] = {}
    for (agent, n), points in curves.items():
        sc = chain_scenario(n, mode="graded")
        for p in points:
            for i, seed in enumerate(seeds):
                spec = RunSpec.build(sc, agent=agent, mode="graded", seed_index=i, seed=seed,
                                     steps=steps, overrides=p.overrides or None)
                out.setdefault(spec.run_id, spec)
    return list(out.values())


def evaluated(
    records: Sequence[Record], agent: str, levels: int, overrides: Mapping[str, Any],
    *, steps: int | None = None,
) -> list[Record]:
    """The records of ``agent`` on the graded ``levels`` chain run with exactly ``overrides``
    (by the record's ``overrides``), by seed index; ``steps`` picks a run length."""
    from cogarch.agents import AgentSpec

    # what the run's record lists: the preset's values and the overrides (RunSpec.set_params)
    want = overrides_key({**AgentSpec.parse(agent).overrides(), **dict(overrides)})
    out = [r for r in records
           if r["agent"] == agent and r["scenario"] == f"paper-{levels}"
           and r["mode"] == "graded" and overrides_key(r.get("overrides") or {}) == want
           and (steps is None or r["steps"] == steps)]
    return sorted(out, key=lambda r: r["seed_index"])


def _mean(records: Sequence[Record]) -> float:
    return float(np.mean([r["tail_pain"] for r in records])) if records else math.nan


BUDGET_HEADER = ("levels", "learner", "budget (runs)", "completed (pruned)", "best trial",
                 "tuning seeds: tail pain", "evaluation seeds: tail pain (mean ± sd)")


def budget_rows(
    curves: Mapping[tuple[str, int], Sequence[Point]], records: Sequence[Record],
    label: Any = str,
) -> list[list[str]]:
    """One row per (size, learner, budget): the best-so-far trial, its tuning-seed value and
    its tail pain on the evaluation seeds."""
    from cogarch.paper.floors import mean_sd

    rows = []
    for (agent, n), points in sorted(curves.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        for p in points:
            rs = evaluated(records, agent, n, p.overrides)
            rows.append([str(n), label(agent), str(p.budget), f"{p.completed} ({p.pruned})",
                         str(p.trial),
                         f"{p.value:.4f}",
                         mean_sd([r["tail_pain"] for r in rs]) if rs else "-"])
    return rows


def budget_sentences(
    curves: Mapping[tuple[str, int], Sequence[Point]], records: Sequence[Record],
    label: Any = str,
) -> list[str]:
    """Per size: each learner's saturation, and the verdict at the largest budget (the best
    learner there by its tuning-seed value), provisional while a learner still improves."""
    out = []
    for n in sorted({n for _, n in curves}):
        parts, still, single = [], [], []
        ends: list[tuple[float, str, Point]] = []
        for (agent, m), points in sorted(curves.items()):
            if m != n or not points:
                continue
            sat = saturation(points)
            end = points[-1]
            ends.append((end.value, agent, end))
            if sat is None:
                parts.append(f"{label(agent)} has one budget only (budget {end.budget})")
                single.append(label(agent))
            else:
                parts.append(
                    f"{label(agent)} {'has flattened' if sat.flat else 'is still improving'} "
                    f"(budget {sat.before} -> {sat.after}: {sat.gain:.1%} on the "
                    "tuning seeds)".replace("%", " %"))
                if not sat.flat:
                    still.append(label(agent))
        if not ends:
            continue
        value, agent, end = min(ends, key=lambda x: (x[0], x[1]))
        tail = _mean(evaluated(records, agent, n, end.overrides))
        verdict = (f"at the largest budgets the best by the tuning seeds is {label(agent)} "
                   f"(budget {end.budget}, {value:.4f} on the tuning seeds, "
                   f"{tail:.4f} on the evaluation seeds)")
        why = ([f"{', '.join(still)} still {'improves' if len(still) == 1 else 'improve'}"]
               if still else []) + (
            [f"{', '.join(single)} {'has' if len(single) == 1 else 'have'} no doubling to judge"]
            if single else [])
        if why:
            verdict += f"; provisional, since {' and '.join(why)}"
        out.append(f"At {n} levels: " + "; ".join(parts) + f"; {verdict}.")
    return out


def budget_figure(
    curves: Mapping[tuple[str, int], Sequence[Point]], records: Sequence[Record], path: Path,
    label: Any = str,
) -> None:
    """One panel per size: evaluation-seed tail pain against the budget in trials' worth of
    runs (log 2 axis), one line per learner."""
    from cogarch.experiments.plots import new_figure, save

    sizes = sorted({n for _, n in curves})
    fig = new_figure(width=4.2 * max(1, len(sizes)), height=3.4)
    for j, n in enumerate(sizes):
        ax = fig.add_subplot(1, len(sizes), j + 1)
        for (agent, m), points in sorted(curves.items()):
            if m != n or not points:
                continue
            xs = [p.budget for p in points]
            ys = [_mean(evaluated(records, agent, n, p.overrides)) for p in points]
            ax.plot(xs, ys, marker="o", label=label(agent))
        ax.set_xscale("log", base=2)
        ax.set_xlabel("budget (trials' worth of runs)")
        ax.set_ylabel("tail pain, evaluation seeds")
        ax.set_title(f"{n} levels (graded)", fontsize="medium")
        ax.legend(fontsize="small")
    save(fig, path)


def multiples_at(levels: int) -> tuple[int, ...]:
    """The experience multiples run at ``levels``: 1, 4, 16, and 64 at 6 and 10 levels."""
    return (*MULTIPLES, *((LONG_MULTIPLE,) if levels in LONG_LEVELS else ()))


def experience_plan(
    params: Mapping[tuple[str, int], Mapping[str, Any]], *, seeds: Sequence[int],
    multiples: Mapping[int, Sequence[int]] | None = None, steps: int | None = None,
) -> list[RunSpec]:
    """Each ``(agent, levels)`` of ``params`` (with those overrides) for each multiple of the
    chain's steps (``steps`` instead of the chain's own when given), graded, on ``seeds``."""
    out = []
    for (agent, n), over in params.items():
        sc = chain_scenario(n, mode="graded")
        base = sc.steps if steps is None else steps
        for m in (multiples or {}).get(n, multiples_at(n)):
            for i, seed in enumerate(seeds):
                out.append(RunSpec.build(sc, agent=agent, mode="graded", seed_index=i,
                                         seed=seed, steps=m * base,
                                         overrides=dict(over) or None))
    return out


def experience_tails(
    records: Sequence[Record], agent: str, levels: int, overrides: Mapping[str, Any],
    *, base: int, multiples: Sequence[int],
) -> dict[int, float]:
    """Mean evaluation tail pain per multiple (NaN where not run)."""
    return {m: _mean(evaluated(records, agent, levels, overrides, steps=m * base))
            for m in multiples}


@dataclass(frozen=True)
class Experience:
    """One size's experience curve as the conclusions quote it (:func:`experience_claims`)."""

    levels: int
    rl: str  # the best tuned RL agent's table label
    base: int  # the chain's steps: experience 1x
    tails: Mapping[int, float]  # multiple of ``base`` -> the RL agent's mean tail pain
    ml: Mapping[str, float]  # ML preset's table label -> its mean tail pain at 1x
    #: Table labels of the learners at this size whose budget curve has not flattened (no
    #: doubling to judge counts as not flattened); None: no budget curves were drawn.
    improving: tuple[str, ...] | None = None


def _flat(points: Sequence[Point]) -> bool:
    sat = saturation(points)
    return sat is not None and sat.flat


def experience_claims(
    tails: Mapping[tuple[str, int], Mapping[int, float]], *, base: Mapping[int, int],
    ml_agents: Sequence[str], curves: Mapping[tuple[str, int], Sequence[Point]] | None = None,
    label: Any = str,
) -> list[Experience]:
    """The experience curves (``tails``: per (agent, size) the mean tail per multiple, as the
    experience table has them; ``base``: each size's steps at 1x) as the conclusions take them:
    per size and RL agent its tails, each ML preset's at 1x, and which learners' budget curves
    (``curves``, if drawn) still improve. Sizes ascending."""
    out = []
    for (agent, n), row in sorted(tails.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        if agent in ml_agents:
            continue
        ml = {label(m): tails[(m, n)][1] for m in ml_agents if 1 in tails.get((m, n), {})}
        improving = None if curves is None else tuple(
            label(a) for (a, k), pts in sorted(curves.items()) if k == n and pts
            and not _flat(pts))
        out.append(Experience(n, label(agent), base[n], dict(row), ml, improving))
    return out


def steps_to_reach(tails: Mapping[int, float], target: float, *, base: int) -> int | None:
    """The steps of the first multiple whose tail pain is at or below ``target`` (None: not
    within the multiples run)."""
    for m in sorted(tails):
        if math.isfinite(tails[m]) and tails[m] <= target:
            return m * base
    return None


__all__ = [
    "BUDGETS",
    "BUDGET_HEADER",
    "ChainStudy",
    "Experience",
    "LONG_LEVELS",
    "LONG_MULTIPLE",
    "MULTIPLES",
    "Point",
    "SATURATED",
    "Saturation",
    "budget_figure",
    "budget_rows",
    "budget_sentences",
    "completed_trials",
    "curve",
    "curve_plan",
    "evaluated",
    "experience_claims",
    "experience_plan",
    "experience_tails",
    "load_curve",
    "multiples_at",
    "read_chain_study",
    "saturation",
    "steps_to_reach",
]
