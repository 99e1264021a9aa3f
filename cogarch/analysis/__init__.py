"""Analyses on the true model of a world: what the best possible policy achieves.

These read the rules (they are the judge, not a learner): :mod:`.floor` computes the exact
average-pain optimum of a small world by relative value iteration; :mod:`.oracle_search`
chooses the oracle's parameter by search on simulated runs of the true world.
"""

from cogarch.analysis.floor import (
    Floor,
    FloorError,
    FloorModel,
    FloorPolicyAgent,
    build_model,
    exact_floor,
    rate_bound,
)

__all__ = [
    "Floor",
    "FloorError",
    "FloorModel",
    "FloorPolicyAgent",
    "build_model",
    "exact_floor",
    "rate_bound",
]
