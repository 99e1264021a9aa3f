"""Crafter's metrics over the seeds of a comparison: what its scoreboard reports per method.

Each record of a crafter run holds its own success rates and score (``record["world"]``, from
:func:`cogarch.world.crafter.crafter_metrics`, computed over the run's finished episodes as
Crafter's ``analysis/common.py`` does per seed). Across seeds, as Crafter's scoreboard does,
the success rates and the score are averaged; the spread is the sample standard deviation.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.run.record import Record


@dataclass(frozen=True)
class CrafterSummary:
    """One agent's Crafter metrics over its seeds (None where no seed finished an episode)."""

    agent: str
    seeds: int
    episodes: int
    score_mean: float | None
    score_sd: float | None
    reward: float | None
    length: float | None
    success_rates: dict[str, float | None]


def is_crafter(records: Sequence[Record]) -> bool:
    """Whether these are records of crafter runs (they carry Crafter's metrics)."""
    return bool(records) and all(
        isinstance(r.get("world"), dict) and r["world"].get("kind") == "crafter" for r in records
    )


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def summarize_crafter(agent: str, records: Sequence[Record]) -> CrafterSummary:
    """Mean over seeds of each seed's success rates, score, episode reward and length."""
    worlds = [r["world"] for r in records]
    scores = [w["score"] for w in worlds if w["score"] is not None]
    names = list(worlds[0]["success_rates"]) if worlds else []
    rates = {
        name: _mean([w["success_rates"][name] for w in worlds
                     if w["success_rates"][name] is not None])
        for name in names
    }
    return CrafterSummary(
        agent=agent,
        seeds=len(records),
        episodes=sum(int(w["episodes"]) for w in worlds),
        score_mean=_mean(scores),
        score_sd=float(np.std(scores, ddof=1)) if len(scores) > 1 else None,
        reward=_mean([w["episode_reward"] for w in worlds if w["episode_reward"] is not None]),
        length=_mean([w["episode_length"] for w in worlds if w["episode_length"] is not None]),
        success_rates=rates,
    )
