"""The paper's RL/ML claim measured across world calibrations.

The paper states its worlds in words: it gives no pain cap, threshold or growth rate. The ratio
of RL's pain to ML's that a world can show depends on them: with pain capped at 1 and a
threshold of 0.2, ML's tail pain cannot fall far below the threshold while RL's cannot rise
above the cap, so the ratio is bounded by our calibration, not by the learners. This
experiment runs the same learners on a grid of calibrations (cap 1 or uncapped, threshold 0.05
or 0.2, rate 0.002 or 0.02) at several sizes, graded worlds, the reproduction's seeds, and
reports per cell the best RL agent's ratio to both ML presets: the tail ratio and the ratio of
the moving averages after ML (paper preset) has learned everything, which is how the paper
reads its curves (median, 95th percentile, maximum).

"Uncapped" sets each pain's ``max`` to a value the run cannot reach (its initial value plus
its rate times the run's length, plus one), so the pain grows until it is relieved.

**Robust to the RL parameters** (:func:`winners`, :func:`plan_sets`, ``cells(sets=...)``): a
cell's statement rests on one parameter set of its best RL agent, its study's best on the
tuning seeds. With the best few sets of that study (its best completed trials, best first,
:attr:`cogarch.paper.tuned.Study.best_sets`), run for the size's best-ranked agent only, each
cell also gives the range of the ratio over them, and the conclusions say at which sizes the
paper's range is reached with all of them, with some, or with none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import json

from cogarch.experiments import aggregate
from cogarch.paper.published import RATIO_RANGE
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Scenario

ML_PAPER, ML_EXTENDED = "ml@paper", "ml@extended"
#: The measure "after ML learned all" starts at this field of ML's (paper preset) record.
LEARNED = "learned_all_at"
#: Per (agent, levels): the best few parameter sets of its study, best first; the first is the
#: one the cell reports, the others give its range.
ParameterSets = Mapping[tuple[str, int], Sequence[Mapping[str, Any]]]


@dataclass(frozen=True, order=True)
class Calibration:
    """One world calibration: every pain's cap (None: uncapped), threshold and growth rate."""

    cap: float | None
    threshold: float
    rate: float

    @property
    def key(self) -> str:
        """A short name that is also a scenario-name suffix (no dots): ``cap1-t0p2-r0p02``."""
        cap = "uncapped" if self.cap is None else f"cap{self.cap:g}"
        return f"{cap}-t{self.threshold:g}-r{self.rate:g}".replace(".", "p")

    @property
    def label(self) -> str:
        cap = "uncapped" if self.cap is None else f"cap {self.cap:g}"
        return f"{cap}, threshold {self.threshold:g}, rate {self.rate:g}"

    def apply(self, scenario: Scenario) -> Scenario:
        """``scenario`` with every pain recalibrated, renamed ``NAME-KEY``."""
        data = scenario.model_dump(mode="json")
        for pain in data["pains"].values():
            pain["rate"], pain["threshold"] = self.rate, self.threshold
            if self.cap is None:  # a max the run cannot reach
                pain["max"] = float(math.ceil(pain.get("initial", 0.0)
                                              + self.rate * scenario.steps + 1.0))
            else:
                pain["max"] = self.cap
        data["name"] = f"{scenario.name}-{self.key}"
        return Scenario.model_validate(data)


#: The shipped worlds' calibration (docs/calibration.md).
DEFAULT = Calibration(cap=1.0, threshold=0.2, rate=0.02)
#: The grid: cap 1 and uncapped, threshold 0.05 and 0.2, rate 0.002 and 0.02.
GRID: tuple[Calibration, ...] = tuple(
    Calibration(cap, t, r) for cap in (1.0, None) for t in (0.05, 0.2) for r in (0.002, 0.02)
)


def paper_range(levels: int) -> tuple[float, float]:
    """The paper's RL/ML ratio after convergence at ``levels`` (10-250 at 6, 100-1000 at
    10-18); a size the paper did not run takes the range of the nearest size it did."""
    return RATIO_RANGE[min(RATIO_RANGE, key=lambda n: (abs(n - levels), n))]


def world(levels: int, calibration: Calibration) -> Scenario:
    """The graded ``levels``-level chain, recalibrated."""
    return calibration.apply(chain_scenario(levels, mode="graded"))


def plan(
    *,
    levels: Sequence[int],
    calibrations: Sequence[Calibration],
    rl_agents: Sequence[str],
    seeds: Sequence[int],
    params: Mapping[str, Mapping[str, Any]] | None = None,
    steps: int | None = None,
) -> list[RunSpec]:
    """Every run: per size and calibration, both ML presets and each RL agent on every seed.

    ``params`` gives per agent (as named in ``rl_agents``) parameter overrides, e.g. the best
    parameters of a tuning study.
    """
    tasks = []
    for n in levels:
        for cal in calibrations:
            sc = world(n, cal)
            for agent in (ML_PAPER, ML_EXTENDED, *rl_agents):
                over = dict((params or {}).get(agent, {}))
                for i, seed in enumerate(seeds):
                    tasks.append(RunSpec.build(sc, agent=agent, mode="graded", seed_index=i,
                                               seed=seed, steps=steps, overrides=over or None))
    return tasks


@dataclass(frozen=True)
class Cell:
    """One (size, calibration) cell: the best RL agent and its ratios to ML."""

    levels: int
    calibration: Calibration
    best_rl: str
    tails: dict[str, float]  # mean tail pain per agent
    tail_ratio: dict[str, float]  # best RL / ML preset, geometric mean over paired seeds
    tail_ratio_text: dict[str, str]
    after: tuple[float, float, float] | None  # median, 95th percentile, max (vs ML paper)
    after_seeds: tuple[int, int]  # seeds where ML learned all, seeds
    #: Per ML preset: (lowest, highest) tail ratio over the best RL agent's parameter sets
    #: (``cells(sets=...)``); empty when the cell rests on one set.
    ratio_range: dict[str, tuple[float, float]] = field(default_factory=dict)
    sets: int = 1  # parameter sets the range covers

    def holds(self, ml: str = ML_PAPER) -> str | None:
        """Whether the ratio to ``ml`` reaches the paper's range with ``all``, ``some`` or
        ``none`` of the parameter sets (None: one set, nothing to say)."""
        if self.sets < 2 or ml not in self.ratio_range:
            return None
        lo, hi = self.ratio_range[ml]
        return "all" if self.reaches(lo) else "some" if self.reaches(hi) else "none"

    @property
    def paper(self) -> tuple[float, float]:
        return paper_range(self.levels)

    def reaches(self, value: float) -> bool:
        """Whether ``value`` is at least the low end of the paper's range."""
        return math.isfinite(value) and value >= self.paper[0]


def _key(overrides: Mapping[str, Any] | None) -> str:
    """A parameter set as a record holds it, comparable after a JSON round trip."""
    return json.dumps(dict(overrides or {}), sort_keys=True)


def _with(runs: Sequence[Record], overrides: Mapping[str, Any]) -> list[Record]:
    """The runs made with exactly ``overrides`` (none: the runs with no overrides)."""
    want = _key(overrides)
    return [r for r in runs if _key(r.get("overrides")) == want]


def _ranges(
    runs: Sequence[Record], ml_runs: Mapping[str, Sequence[Record]],
    sets: Sequence[Mapping[str, Any]],
) -> tuple[dict[str, tuple[float, float]], int]:
    """(lowest, highest) tail ratio to each ML preset over the parameter sets that ran, and
    how many did (a set counts once, and only where it has runs)."""
    distinct = list({_key(s): s for s in sets}.values())
    by_set = [rs for rs in (_with(runs, s) for s in distinct) if rs]
    out = {}
    for ml, mls in ml_runs.items():
        ratios = [aggregate.geometric_mean(aggregate.tail_ratios(rs, mls)) for rs in by_set]
        ratios = [r for r in ratios if math.isfinite(r)]
        if len(ratios) > 1:
            out[ml] = (min(ratios), max(ratios))
    return out, len(by_set)


def cells(
    records: Sequence[Record],
    *,
    levels: Sequence[int],
    calibrations: Sequence[Calibration],
    rl_agents: Sequence[str],
    ranking: Mapping[tuple[str, int], float],
    sets: ParameterSets | None = None,
) -> list[Cell]:
    """The grid's cells from its records (the runs :func:`plan` made).

    Each cell's best RL agent is the one of lowest ``ranking[(agent, levels)]``, its mean tail
    pain on the tuning seeds (:func:`ranking_of`), never its tail on the cell's evaluation
    seeds, which only report; an agent without a ranking at a size cannot be chosen, and a
    cell where none has one is left out.

    With ``sets`` (the best few parameter sets of each study, best first, the others run by
    :func:`plan_sets`), an agent's runs are those of its first set, and a cell gives the range
    of its best RL agent's ratios over all of them that ran.
    """
    out = []
    for n in levels:
        for cal in calibrations:
            name = world(n, cal).name
            every = {a: aggregate.select(records, scenario=name, agent=a, mode="graded")
                     for a in (ML_PAPER, ML_EXTENDED, *rl_agents)}
            runs = {a: _with(rs, sets[(a, n)][0]) if sets and sets.get((a, n)) else rs
                    for a, rs in every.items()}
            tails = {a: float(np.mean([r["tail_pain"] for r in rs]))
                     for a, rs in runs.items() if rs}
            present = [a for a in rl_agents if a in tails and (a, n) in ranking]
            if not present or ML_PAPER not in tails:
                continue
            best = min(present, key=lambda a: (ranking[(a, n)], a))
            ratio, text = {}, {}
            for ml in (ML_PAPER, ML_EXTENDED):
                if runs[ml]:
                    r = aggregate.tail_ratios(runs[best], runs[ml])
                    ratio[ml] = aggregate.geometric_mean(r)
                    text[ml] = aggregate.ratio_text(r)
            after_rows = [a for a in aggregate.ratio_after(runs[best], runs[ML_PAPER],
                                                           start=LEARNED) if a.size]
            pooled = np.concatenate(after_rows) if after_rows else np.array([])
            pooled = pooled[np.isfinite(pooled)]
            after = None if pooled.size == 0 else (
                float(np.median(pooled)), float(np.percentile(pooled, 95)), float(pooled.max())
            )
            learned = sum(r[LEARNED] is not None for r in runs[ML_PAPER])
            spread, used = _ranges(every[best], {ml: runs[ml] for ml in ratio},
                                   (sets or {}).get((best, n), ()))
            out.append(Cell(n, cal, best, tails, ratio, text, after,
                            (learned, len(runs[ML_PAPER])), spread, max(used, 1)))
    return out


def _g(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{value:.3g}"


HEADER = (
    "levels",
    "calibration",
    "best RL (mean tail)",
    "ML paper tail",
    "ML extended tail",
    "best RL / ML paper (tail)",
    "best RL / ML extended (tail)",
    "after ML learned all: median / p95 / max",
    "paper's ratio",
)


def _with_range(cell: Cell, ml: str) -> str:
    """The tail ratio's text, then its range over the parameter sets where there is one."""
    text = cell.tail_ratio_text.get(ml, "-")
    if ml not in cell.ratio_range:
        return text
    lo, hi = cell.ratio_range[ml]
    return f"{text}; best {cell.sets} sets {_g(lo)}-{_g(hi)}"


def rows(cell_list: Sequence[Cell]) -> list[list[str]]:
    """The table of :data:`HEADER`, one row per cell."""
    out = []
    for c in cell_list:
        lo, hi = c.paper
        after = ("ML never learned all" if c.after is None else
                 " / ".join(_g(v) for v in c.after)) + f" ({c.after_seeds[0]}/{c.after_seeds[1]})"
        out.append([
            str(c.levels),
            c.calibration.label,
            f"{c.best_rl} ({c.tails[c.best_rl]:.4g})",
            f"{c.tails[ML_PAPER]:.4g}",
            f"{c.tails[ML_EXTENDED]:.4g}" if ML_EXTENDED in c.tails else "-",
            _with_range(c, ML_PAPER),
            _with_range(c, ML_EXTENDED),
            after,
            f"{lo:g}-{hi:g}",
        ])
    return out


def conclusions(cell_list: Sequence[Cell]) -> list[str]:
    """Sentences from the numbers: where the paper's magnitudes appear, and where they do not."""
    if not cell_list:
        return ["No cell of the grid has both ML and an RL agent: nothing to conclude."]
    out = []
    by_cal: dict[Calibration, list[Cell]] = {}
    for c in cell_list:
        by_cal.setdefault(c.calibration, []).append(c)
    for cal, cs in sorted(by_cal.items(), key=lambda kv: kv[0].key):
        tail_hits = [c.levels for c in cs if c.reaches(c.tail_ratio.get(ML_PAPER, math.nan))]
        after_hits = [c.levels for c in cs if c.after is not None and c.reaches(c.after[0])]
        top = max(cs, key=lambda c: c.tail_ratio.get(ML_PAPER, -math.inf))
        where = ", ".join(str(n) for n in tail_hits) or "no size"
        out.append(
            f"{cal.label}: the best RL agent's tail pain over ML paper's reaches the low end of "
            f"the paper's range at {where} ({len(tail_hits)} of {len(cs)} sizes; largest "
            f"{_g(top.tail_ratio.get(ML_PAPER, math.nan))} at {top.levels} levels, "
            f"{top.best_rl}); the median ratio after ML learned all reaches it at "
            f"{', '.join(str(n) for n in after_hits) or 'no size'}."
            + _robustness(cs)
        )
    return out


def _robustness(cs: Sequence[Cell]) -> str:
    """Where the reach of the paper's range holds for every one of the best RL agent's
    parameter sets, for some, for none ("" when no cell has more than one set)."""
    said = {c.levels: c.holds() for c in cs if c.holds() is not None}
    if not said:
        return ""
    k = max(c.sets for c in cs)

    def at(kind: str) -> str:
        return ", ".join(str(n) for n, h in sorted(said.items()) if h == kind) or "no size"

    return (f" Over the best {k} parameter sets of each size's study it reaches the low end "
            f"of the paper's range with all of them at {at('all')}, with some but not all at "
            f"{at('some')}, with none at {at('none')}.")


def summary(cell_list: Sequence[Cell]) -> str:
    """One sentence over the whole grid: the range of the best RL / ML paper tail ratio and how
    many cells reach the paper's range (empty when there are no cells)."""
    ratios = [(c.tail_ratio.get(ML_PAPER, math.nan), c) for c in cell_list]
    ratios = [(r, c) for r, c in ratios if math.isfinite(r)]
    if not ratios:
        return ""
    lo, hi = min(ratios, key=lambda x: x[0]), max(ratios, key=lambda x: x[0])
    hits = [c for r, c in ratios if c.reaches(r)]
    sizes = ", ".join(str(n) for n in sorted({c.levels for _, c in ratios}))
    verdict = (f"it reaches the low end of the paper's range in {len(hits)} of them ("
               + "; ".join(f"{c.calibration.label} at {c.levels} levels" for c in hits) + ")"
               if hits else "none of them reaches the low end of the paper's range")
    spread = [c.ratio_range[ML_PAPER] for _, c in ratios if ML_PAPER in c.ratio_range]
    over = ("" if not spread else
            f" Over each cell's best {max(c.sets for _, c in ratios)} parameter sets it runs "
            f"from {min(a for a, _ in spread):.3g} to {max(b for _, b in spread):.3g}; "
            f"{sum(c.holds() == 'all' for _, c in ratios)} cells reach the paper's range with "
            "every one of them.")
    return (
        f"Across the {len(ratios)} cells of the calibration grid ({sizes} levels; cap 1 or "
        "uncapped, threshold 0.05 or 0.2, rate 0.002 or 0.02; the tuned parameters of each "
        f"size), the best RL agent's tail pain over ML paper's runs from {lo[0]:.3g} "
        f"({lo[1].calibration.label}, {lo[1].levels} levels) to {hi[0]:.3g} "
        f"({hi[1].calibration.label}, {hi[1].levels} levels); {verdict}.{over}"
    )


def heatmap(cell_list: Sequence[Cell], path: Path) -> None:
    """Best RL / ML paper tail ratio per (calibration, size), colour and label on one log10
    scale (the colour bar is labelled in ratio units)."""
    from matplotlib.colors import LogNorm

    from cogarch.experiments.plots import new_figure, save

    levels = sorted({c.levels for c in cell_list})
    cals = sorted({c.calibration for c in cell_list}, key=lambda c: c.key)
    grid = np.full((len(cals), len(levels)), np.nan)
    for c in cell_list:
        grid[cals.index(c.calibration), levels.index(c.levels)] = c.tail_ratio.get(ML_PAPER,
                                                                                    np.nan)
    finite = grid[np.isfinite(grid) & (grid > 0)]
    lo = float(finite.min()) if finite.size else 0.1
    hi = float(finite.max()) if finite.size else 10.0
    fig = new_figure(width=4.6 + 1.1 * len(levels), height=1.8 + 0.5 * len(cals))
    ax = fig.add_subplot(1, 1, 1)
    norm = LogNorm(vmin=min(lo, 1.0), vmax=max(hi, 1000.0))
    image = ax.imshow(np.where(grid > 0, grid, np.nan), cmap="viridis", norm=norm,
                      aspect="auto", origin="upper")
    for i in range(len(cals)):
        for j in range(len(levels)):
            v = grid[i, j]
            ax.text(j, i, "-" if not np.isfinite(v) else f"{v:.3g}", ha="center", va="center",
                    fontsize="small",
                    color="black" if np.isfinite(v) and norm(v) > 0.6 else "white")
    ax.set_xticks(range(len(levels)), [str(n) for n in levels])
    ax.set_yticks(range(len(cals)), [c.label for c in cals], fontsize="small")
    ax.set_xlabel("levels (graded)")
    ax.set_title("best RL / ML paper\n(tail pain)", fontsize="medium")
    bar = fig.colorbar(image, ax=ax)
    bar.set_label("ratio (log scale); paper: 10-250 at 6, 100-1000 at 10-18")
    save(fig, path)


#: The RL agents of the grid: the tabular learners and TD-FALCON (a deep learner's 48 runs per
#: size would cost as much as the rest of the reproduction).
GRID_RL = ("falcon", "q", "dyna")
#: Seeds per cell: the first three of the reproduction's evaluation seeds.
GRID_SEEDS = 3


def ranking_plan(
    missing: Sequence[tuple[str, int]], *, seeds: int = GRID_SEEDS, steps: int | None = None,
    params: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[RunSpec]:
    """Runs that rank the agents a contest did not tune at a size: each ``(agent, levels)`` of
    ``missing`` on the first ``seeds`` tuning seeds (1001, ...), the shipped graded chain (the
    calibration the contest's studies rank in), at its defaults or with ``params[agent]``."""
    from cogarch.tuning.study import tuning_seeds

    out = []
    for agent, n in missing:
        sc = chain_scenario(n, mode="graded")
        over = dict((params or {}).get(agent, {}))
        for i, seed in enumerate(tuning_seeds(seeds)):
            out.append(RunSpec.build(sc, agent=agent, mode="graded", seed_index=i, seed=seed,
                                     steps=steps, overrides=over or None))
    return out


def ranking_of(
    studied: Mapping[tuple[str, int], float], records: Sequence[Record],
    missing: Sequence[tuple[str, int]],
) -> dict[tuple[str, int], float]:
    """Each grid agent's tuning-seed value per size: a study's best value where the contest
    tuned it (``studied``), else the mean tail of its :func:`ranking_plan` runs in
    ``records``."""
    out = dict(studied)
    for agent, n in missing:
        rs = aggregate.select(records, scenario=chain_scenario(n).name, agent=agent,
                              mode="graded")
        if rs:
            out[(agent, n)] = float(np.mean([r["tail_pain"] for r in rs]))
    return out


def winners(
    sets: ParameterSets, ranking: Mapping[tuple[str, int], float], *,
    rl_agents: Sequence[str] = GRID_RL,
) -> dict[tuple[str, int], tuple[Mapping[str, Any], ...]]:
    """Per size, the sets of the RL agent of ``rl_agents`` with the lowest ``ranking`` among
    those in ``sets`` (a study's best value on the tuning seeds): the one agent of a size
    whose range the cells give, so the others' runs need not be made."""
    out: dict[tuple[str, int], tuple[Mapping[str, Any], ...]] = {}
    for n in sorted({n for _, n in sets}):
        ranked = [a for a in rl_agents if (a, n) in sets and (a, n) in ranking and sets[(a, n)]]
        if ranked:
            best = min(ranked, key=lambda a: (ranking[(a, n)], a))
            out[(best, n)] = tuple(sets[(best, n)])
    return out


def plan_sets(
    sets: ParameterSets, *, seeds: Sequence[int], steps: int | None = None,
    calibrations: Sequence[Calibration] = GRID,
) -> list[RunSpec]:
    """The runs a cell's range needs beyond :func:`plan_with`'s: each (agent, size)'s sets
    after its first (which :func:`plan_with` runs) on every calibration, graded, ``seeds``; a
    set repeated is run once."""
    out = []
    for (agent, n), chosen in sets.items():
        first = _key(chosen[0]) if chosen else None
        rest = [s for k, s in {_key(s): s for s in chosen}.items() if k != first]
        for cal in calibrations:
            sc = world(n, cal)
            for over in rest:
                for i, seed in enumerate(seeds):
                    out.append(RunSpec.build(sc, agent=agent, mode="graded", seed_index=i,
                                             seed=seed, steps=steps,
                                             overrides=dict(over) or None))
    return out


def plan_with(
    params_at: Mapping[int, Mapping[str, Mapping[str, Any]]],
    *,
    levels: Sequence[int],
    seeds: Sequence[int],
    rl_agents: Sequence[str] = GRID_RL,
    steps: int | None = None,
) -> list[RunSpec]:
    """:func:`plan` size by size, each size with its own parameters (a contest's tuned ones;
    an agent without them at a size runs at its defaults there)."""
    out: list[RunSpec] = []
    for n in levels:
        out += plan(levels=[n], calibrations=GRID, rl_agents=rl_agents, seeds=seeds,
                    params=params_at.get(n, {}), steps=steps)
    return out


__all__ = [
    "DEFAULT",
    "GRID_RL",
    "GRID_SEEDS",
    "ParameterSets",
    "winners",
    "plan_sets",
    "plan_with",
    "ranking_of",
    "ranking_plan",
    "GRID",
    "HEADER",
    "Calibration",
    "Cell",
    "cells",
    "conclusions",
    "heatmap",
    "paper_range",
    "plan",
    "rows",
    "summary",
    "world",
]
