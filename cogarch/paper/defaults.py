"""One default set per learner, chosen across sizes on the tuning seeds (issue 28).

A learner's studies (one per chain size) each propose their best few completed trials
(:func:`candidates`); every candidate then runs at *every* size on the tuning seeds
(:func:`default_plan`), and the default is the candidate with the lowest geometric mean over
sizes of its mean tail pain there (:func:`standings`). The geometric mean weighs every size
alike: tail pains run from about 0.05 at 6 levels to about 0.9 at 18, and a plain mean would
pick what is best at 18 levels alone. The evaluation seeds play no part: they only report.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from cogarch.paper.budget import completed_trials, evaluated
from cogarch.run.params import overrides_key
from cogarch.run.record import Record
from cogarch.run.spec import RunSpec
from cogarch.scenario.builtin import chain_scenario

if TYPE_CHECKING:
    import optuna

#: Candidates each study proposes: its best completed trials by tuning-seed value.
PER_STUDY = 3


@dataclass(frozen=True)
class Candidate:
    """A parameter set proposed by the study at ``levels``: its trial ``trial``, whose mean tail
    pain on the tuning seeds was ``value`` there."""

    levels: int
    trial: int
    value: float
    overrides: dict[str, Any]

    @property
    def name(self) -> str:
        return f"paper-{self.levels} trial {self.trial}"


@dataclass(frozen=True)
class Standing:
    """A candidate's mean tail pain on the tuning seeds at each size, and their geometric mean
    (``score``: lower is better; NaN while a size has no records)."""

    candidate: Candidate
    tails: dict[int, float]
    score: float


def candidates(studies: Mapping[int, optuna.Study], *, k: int = PER_STUDY,
               budget: int | None = None) -> list[Candidate]:
    """The ``k`` best completed trials of each study (keyed by chain size, taken in ascending
    size), a tie to the earlier trial; a parameter set two studies propose is kept once, under
    the smaller size. With ``budget``, only the trials a study of that budget runs
    (:func:`cogarch.tuning.study.within`): a study run past the contest's budget proposes
    what the contest's study would have."""
    out: list[Candidate] = []
    seen: set[str] = set()
    for levels in sorted(studies):
        ranked = sorted(completed_trials(studies[levels], budget),
                        key=lambda t: (float(t.value or 0.0), t.number))
        for t in ranked[:k]:
            overrides = dict(t.user_attrs["overrides"])
            if overrides_key(overrides) in seen:
                continue
            seen.add(overrides_key(overrides))
            out.append(Candidate(levels, t.number, float(t.value or 0.0), overrides))
    return out


def default_plan(agent: str, cands: Sequence[Candidate], *, levels: Sequence[int],
                 seeds: Sequence[int], steps: int | None = None) -> list[RunSpec]:
    """Every candidate at every size on ``seeds`` (graded, the chain's own steps unless
    ``steps``), built as a study builds its trial's runs, so a candidate's runs at its own size
    repeat its trial's."""
    out: dict[str, RunSpec] = {}
    for n in levels:
        sc = chain_scenario(n, mode="graded")
        for c in cands:
            for i, seed in enumerate(seeds):
                spec = RunSpec.build(sc, agent=agent, mode="graded", seed_index=i, seed=seed,
                                     steps=steps or sc.steps, overrides=c.overrides or None)
                out.setdefault(spec.run_id, spec)
    return list(out.values())


def standings(agent: str, cands: Sequence[Candidate], records: Sequence[Record], *,
              levels: Sequence[int]) -> list[Standing]:
    """The candidates best first: by the geometric mean over ``levels`` of their mean tail pain
    in ``records`` (tuning-seed runs), a tie to the earlier candidate."""
    rows = []
    for c in cands:
        tails = {}
        for n in levels:
            rs = evaluated(records, agent, n, c.overrides)
            tails[n] = float(np.mean([r["tail_pain"] for r in rs])) if rs else math.nan
        values = list(tails.values())
        # a tail pain of exactly 0 would make the log -inf: floor it at a billionth
        score = (math.nan if any(math.isnan(v) for v in values)
                 else float(math.exp(np.mean(np.log(np.maximum(values, 1e-9))))))
        rows.append(Standing(c, tails, score))
    order = sorted(range(len(rows)), key=lambda i: (math.isnan(rows[i].score),
                                                    rows[i].score, i))
    return [rows[i] for i in order]
