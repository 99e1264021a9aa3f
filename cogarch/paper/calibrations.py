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
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.experiments import aggregate
from cogarch.paper.published import RATIO_RANGE
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.model import Scenario

ML_PAPER, ML_EXTENDED = "ml@paper", "ml@extended"
#: The measure "after ML learned all" starts at this field of ML's (paper preset) record.
LEARNED = "learned_all_at"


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

    @property
    def paper(self) -> tuple[float, float]:
        return paper_range(self.levels)

    def reaches(self, value: float) -> bool:
        """Whether ``value`` is at least the low end of the paper's range."""
        return math.isfinite(value) and value >= self.paper[0]


def cells(
    records: Sequence[Record],
    *,
    levels: Sequence[int],
    calibrations: Sequence[Calibration],
    rl_agents: Sequence[str],
    ranking: Mapping[tuple[str, int], float],
) -> list[Cell]:
    """The grid's cells from its records (the runs :func:`plan` made).

    Each cell's best RL agent is the one of lowest ``ranking[(agent, levels)]``, its mean tail
    pain on the tuning seeds (:func:`ranking_of`), never its tail on the cell's evaluation
    seeds, which only report; an agent without a ranking at a size cannot be chosen, and a
    cell where none has one is left out.
    """
    out = []
    for n in levels:
        for cal in calibrations:
            name = world(n, cal).name
            runs = {a: aggregate.select(records, scenario=name, agent=a, mode="graded")
                    for a in (ML_PAPER, ML_EXTENDED, *rl_agents)}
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
            out.append(Cell(n, cal, best, tails, ratio, text, after,
                            (learned, len(runs[ML_PAPER]))))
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
            c.tail_ratio_text.get(ML_PAPER, "-"),
            c.tail_ratio_text.get(ML_EXTENDED, "-"),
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
        )
    return out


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
    return (
        f"Across the {len(ratios)} cells of the calibration grid ({sizes} levels; cap 1 or "
        "uncapped, threshold 0.05 or 0.2, rate 0.002 or 0.02; the tuned parameters of each "
        f"size), the best RL agent's tail pain over ML paper's runs from {lo[0]:.3g} "
        f"({lo[1].calibration.label}, {lo[1].levels} levels) to {hi[0]:.3g} "
        f"({hi[1].calibration.label}, {hi[1].levels} levels); {verdict}."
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
