"""Numbers across seeds: pain curves with their spread, paired ratio curves, per-agent summaries.

Runs of different agents are paired by seed index (the same world seed), as the reference asks
for ratios "computed from the same seeds". Curves are the records' ``pain_moving_average``
(window 200, a point every 100 steps). Spread is the full range over seeds (min to max); the
centre of a pain band is the mean, the centre of a ratio band the geometric mean (ratios
multiply, so a 10x and a 0.1x seed average to 1x, not 5x).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from statistics import median
from typing import Any

import numpy as np

from cogarch.run.record import Record



@dataclass(frozen=True)
class Band:
    """A curve over seeds: ``center`` with ``lo``..``hi`` at each of ``steps``; ``n`` seeds."""

    steps: np.ndarray
    center: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    n: int


def curve_matrix(records: Sequence[Record]) -> tuple[np.ndarray, np.ndarray]:
    """(steps, values[seed, point]) of the records' moving-average curves (equal lengths)."""
    if not records:
        raise ValueError("no runs to aggregate")
    curves = [np.asarray(r["pain_moving_average"], dtype=float) for r in records]
    steps = curves[0][:, 0]
    for c in curves[1:]:
        if c.shape != curves[0].shape or not np.array_equal(c[:, 0], steps):
            raise ValueError("runs of different lengths cannot share a curve")
    return steps, np.stack([c[:, 1] for c in curves])


def pain_band(records: Sequence[Record]) -> Band:
    """Mean moving-average pain over seeds, with the min..max range."""
    steps, values = curve_matrix(records)
    return Band(steps, values.mean(axis=0), values.min(axis=0), values.max(axis=0), len(records))


def by_seed(records: Iterable[Record]) -> dict[int, Record]:
    return {int(r["seed_index"]): r for r in records}


def pair(numerator: Sequence[Record], denominator: Sequence[Record]) -> list[tuple[Record, Record]]:
    """Runs of two agents with the same seed index, in seed order."""
    num, den = by_seed(numerator), by_seed(denominator)
    return [(num[i], den[i]) for i in sorted(num.keys() & den.keys())]


def ratio_curves(
    numerator: Sequence[Record], denominator: Sequence[Record]
) -> tuple[np.ndarray, np.ndarray]:
    """(steps, ratio[seed, point]): numerator's moving-average pain over the denominator's."""
    pairs = pair(numerator, denominator)
    if not pairs:
        raise ValueError("no seeds in common")
    steps, num = curve_matrix([p[0] for p in pairs])
    _, den = curve_matrix([p[1] for p in pairs])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(den > 0, num / den, np.nan)
    return steps, ratio


def ratio_band(numerator: Sequence[Record], denominator: Sequence[Record]) -> Band:
    """Paired ratio curve: geometric mean over seeds, with the min..max range."""
    steps, ratio = ratio_curves(numerator, denominator)
    with np.errstate(divide="ignore", invalid="ignore"):
        center = np.exp(np.nanmean(np.log(ratio), axis=0))
    return Band(steps, center, np.nanmin(ratio, axis=0), np.nanmax(ratio, axis=0), len(ratio))


def tail_ratios(numerator: Sequence[Record], denominator: Sequence[Record]) -> list[float]:
    """Per seed: numerator's tail pain over the denominator's (NaN where the latter is 0)."""
    return [
        n["tail_pain"] / d["tail_pain"] if d["tail_pain"] > 0 else float("nan")
        for n, d in pair(numerator, denominator)
    ]


def ratio_after(
    numerator: Sequence[Record], denominator: Sequence[Record], *, start: str = "converged_at"
) -> list[np.ndarray]:
    """Per seed: the ratio curve from the step in the denominator's field ``start`` on.

    Empty for a seed whose denominator run never reached ``start`` (the field is null).
    """
    steps, ratio = ratio_curves(numerator, denominator)
    out = []
    for (_, den), row in zip(pair(numerator, denominator), ratio, strict=True):
        at = den[start]
        out.append(row[steps >= at] if at is not None else np.array([]))
    return out


#: What a table shows for ``learned_all_at`` of an agent that keeps no concept graph.
NO_GRAPH = "n/a (no graph)"
#: What a table shows for runs whose moving average never reached the threshold.
NEVER_ABOVE = "never above"


def converged_text(values: Sequence[int | None]) -> str:
    """``converged_at`` over runs as the tables show it.

    A run whose moving average never reached the threshold has ``converged_at`` 0 in its
    record (reference section 6), which is no step it converged at: ML and the oracle in every
    graded world, next to a ``learned_all_at`` of thousands (issue 32). So the runs that rose
    to the threshold are counted as ``median [min-max] k/K`` (k of those K came back below it
    to the end), and the others as ``never above N/RUNS``. The records are unchanged.
    """
    rose = [v for v in values if v != 0]
    never = len(values) - len(rose)
    if not rose:
        return f"{NEVER_ABOVE} {never}/{len(values)}"
    text = Stat.of(rose).count_text()
    return f"{text}; {NEVER_ABOVE} {never}/{len(values)}" if never else text


#: The tables' footnote on ``converged_at``.
CONVERGED_NOTE = (
    "converged_at: of the runs whose moving average rose to the threshold (k/K came back below "
    "it); never above: it never reached it (converged_at 0 in the record)"
)


@dataclass(frozen=True)
class Stat:
    """A step count over seeds: how many runs have one, and its median/min/max among those."""

    count: int
    runs: int
    median: float | None
    lo: int | None
    hi: int | None

    @classmethod
    def of(cls, values: Sequence[int | None]) -> Stat:
        have = [v for v in values if v is not None]
        if not have:
            return cls(0, len(values), None, None, None)
        return cls(len(have), len(values), float(median(have)), min(have), max(have))

    def spread_text(self) -> str:
        """``median [min-max]`` of the runs that have a count (no spread for one run)."""
        spread = f" [{self.lo:,}-{self.hi:,}]" if self.count > 1 else ""
        return f"{self.median:,.0f}{spread}"

    def count_text(self) -> str:
        """``median [min-max] k/K`` (k of K runs have a count), or ``never 0/K``."""
        if self.count == 0:
            return f"never 0/{self.runs}"
        return f"{self.spread_text()} {self.count}/{self.runs}"


@dataclass(frozen=True)
class AgentSummary:
    """One agent's runs on one scenario and mode."""

    agent: str
    runs: int
    learned_all_at: Stat
    converged_at: Stat
    #: :func:`converged_text` of the runs: what the tables show for ``converged_at``.
    converged_text: str
    tail_pain_mean: float
    tail_pain_sd: float
    mean_pain: float


def summarize(agent: str, records: Sequence[Record]) -> AgentSummary:
    tails = np.array([r["tail_pain"] for r in records], dtype=float)
    return AgentSummary(
        agent=agent,
        runs=len(records),
        learned_all_at=Stat.of([r["learned_all_at"] for r in records]),
        converged_at=Stat.of([r["converged_at"] for r in records]),
        converged_text=converged_text([r["converged_at"] for r in records]),
        tail_pain_mean=float(tails.mean()),
        tail_pain_sd=float(tails.std(ddof=1)) if len(tails) > 1 else 0.0,
        mean_pain=float(np.mean([r["mean_pain"] for r in records])),
    )


def select(records: Iterable[Record], **match: Any) -> list[Record]:
    """Records whose fields equal ``match`` (``scenario="paper-6", agent="ml"``), by seed."""
    out = [r for r in records if all(r.get(k) == v for k, v in match.items())]
    return sorted(out, key=lambda r: r["seed_index"])


def geometric_mean(values: Sequence[float]) -> float:
    vals = np.asarray([v for v in values if np.isfinite(v) and v > 0], dtype=float)
    return float(np.exp(np.log(vals).mean())) if len(vals) else float("nan")


def ratio_text(ratios: Sequence[float]) -> str:
    """``geometric mean [min-max]`` of paired ratios, to three significant digits."""
    g = geometric_mean(ratios)
    return f"{g:.3g} [{np.nanmin(ratios):.3g}-{np.nanmax(ratios):.3g}]"
