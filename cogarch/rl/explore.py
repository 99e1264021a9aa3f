"""Exploration every reinforcement learner in cogarch shares: the epsilon schedule, epsilon-greedy.

Epsilon falls linearly from its start to its floor over the first ``explore_fraction`` of the run,
as the reference decays it per trial and reaches its floor about half way through its trials;
the choice is masked to the visible actions, ties broken at random.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Protocol

import numpy as np
from pydantic import Field

from cogarch.events import Reason

#: The reference's exploration: epsilon 0.5 falling to 0.005 (Tan, Lu & Xiao's released code).
EPSILON_START = 0.5
EPSILON_FLOOR = 0.005
#: Fraction of the run over which epsilon falls to its floor (the reference: 990 of 2,000 trials).
EXPLORE_FRACTION = 0.5

#: The exploration fields every RL learner's parameters declare, each defined once here:
#: ``epsilon: Epsilon = EPSILON_START``, ``explore_fraction: ExploreFraction = EXPLORE_FRACTION``,
#: ``epsilon_decay: EpsilonDecay = None``, ``epsilon_min: EpsilonMin = EPSILON_FLOOR``. Annotated
#: types rather than a base class, so each learner keeps its fields in its own order (a base
#: class's fields come first, and that order is what manifests, records and ``--help`` show).
Epsilon = Annotated[float, Field(ge=0.0, le=1.0, description="Initial exploration rate.")]
ExploreFraction = Annotated[
    float,
    Field(
        ge=0.0,
        le=1.0,
        description="Fraction of the run over which epsilon falls linearly to its floor.",
    ),
]
EpsilonDecay = Annotated[
    float | None,
    Field(ge=0.0, description="If set, epsilon falls by this much per step instead."),
]
EpsilonMin = Annotated[float, Field(ge=0.0, le=1.0, description="Floor of epsilon.")]


class ExploreParams(Protocol):
    """The exploration fields every RL learner's parameters have."""

    @property
    def epsilon(self) -> float: ...
    @property
    def epsilon_min(self) -> float: ...
    @property
    def explore_fraction(self) -> float: ...
    @property
    def epsilon_decay(self) -> float | None: ...


@dataclass(frozen=True, slots=True)
class EpsilonSchedule:
    """Epsilon after ``t`` actions: linear from ``start`` to ``floor``.

    By run fraction (default): the floor is reached after ``explore_fraction * horizon`` actions,
    so the schedule follows the run's length. With ``per_step`` set instead, epsilon falls by that
    much per action (cogarch 0.1's schedule, which ignores the horizon).
    """

    start: float = EPSILON_START
    floor: float = EPSILON_FLOOR
    explore_fraction: float = EXPLORE_FRACTION
    horizon: int = 1
    per_step: float | None = None

    def __call__(self, t: int) -> float:
        if self.per_step is not None:
            return max(self.floor, self.start - self.per_step * t)
        span = self.explore_fraction * self.horizon
        if span <= 0 or t >= span:
            return min(self.start, self.floor)
        return max(self.floor, self.start - (self.start - self.floor) * (t / span))

    @classmethod
    def of(cls, params: ExploreParams, *, horizon: int) -> EpsilonSchedule:
        """The schedule of a learner's exploration fields over a run of ``horizon`` actions."""
        return cls(
            start=params.epsilon,
            floor=params.epsilon_min,
            explore_fraction=params.explore_fraction,
            horizon=horizon,
            per_step=params.epsilon_decay,
        )

    @property
    def floor_at(self) -> float:
        """The action count at which epsilon reaches its floor."""
        if self.per_step is not None:
            return (self.start - self.floor) / self.per_step if self.per_step > 0 else float("inf")
        return self.explore_fraction * self.horizon


def greedy_index(q: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the largest value of ``q``; ties broken at random (no draw without a tie)."""
    i = int(q.argmax())  # the first maximum; only a tie costs the full scan and a draw
    if not (q[i + 1 :] == q[i]).any():
        return i
    ties = np.flatnonzero(q == q[i])
    return int(ties[int(rng.integers(len(ties)))])


def epsilon_greedy(
    q: np.ndarray, actions: np.ndarray, *, epsilon: float, rng: np.random.Generator
) -> tuple[int, Reason]:
    """Epsilon-greedy over the visible ``actions`` (``q[i]`` is the value of ``actions[i]``).

    One uniform draw decides explore/exploit; exploring picks a visible action uniformly,
    exploiting the best one, ties at random.
    """
    if rng.random() < epsilon:
        return int(actions[int(rng.integers(len(actions)))]), "explore"
    return int(actions[greedy_index(q, rng)]), "exploit"


__all__ = [
    "EPSILON_FLOOR",
    "EPSILON_START",
    "EXPLORE_FRACTION",
    "Epsilon",
    "EpsilonDecay",
    "EpsilonMin",
    "EpsilonSchedule",
    "ExploreFraction",
    "ExploreParams",
    "epsilon_greedy",
    "greedy_index",
]
