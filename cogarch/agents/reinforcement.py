"""What every reinforcement learner in cogarch shares: reward, readings, exploration, events.

One module, so TD-FALCON, tabular Q, Dyna-Q (and the Gymnasium side) see the same signal and
explore on the same schedule, and a difference between them is a difference of learner.

- **Reward** (:func:`reward`): ``level`` (default) r = 1 - P_p after the step, in [0, 1]. The
  paper scores agents by primitive pain P_p, and a run's return under ``level`` is its step count
  minus the sum of P_p, so maximising the return is minimising the mean pain that is scored.
  ``change`` (r = 0.5 + (P_before - P_after) / 2) rewards the drop of pain; its sum telescopes to
  the first minus the last pain, so it does not rank policies by mean pain (kept as an option).
- **Readings** (:func:`readings`): the availabilities in the scenario's resource order (0.0 where
  a resource is not visible yet) then the primitive pains, clipped to [0, 1]. :func:`state_key`
  bins them for tabular learners.
- **Exploration** (:class:`EpsilonSchedule`, :func:`epsilon_greedy`): epsilon falls linearly from
  its start to its floor over the first ``explore_fraction`` of the run, as the reference decays
  it per trial and reaches its floor about half way through its trials; masked to the visible
  actions, ties broken at random.
- **Events** (:func:`rl_event`): the step-event fields of an RL step (explore/exploit, the top
  Q values, the TD error, extra values such as epsilon and the reward); the runner adds the
  envelope.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Protocol

import numpy as np
from pydantic import Field

from cogarch.events import Learned, Reason, StepEvent
from cogarch.world import Knowledge, Observation, Visibility

RewardMode = Literal["level", "change"]

#: The reference's exploration: epsilon 0.5 falling to 0.005 (Tan, Lu & Xiao's released code).
EPSILON_START = 0.5
EPSILON_FLOOR = 0.005
#: Fraction of the run over which epsilon falls to its floor (the reference: 990 of 2,000 trials).
EXPLORE_FRACTION = 0.5


def reward(before: Observation, after: Observation, mode: RewardMode = "level") -> float:
    """r in [0, 1]: 1 - P_p after the step (``level``), or 0.5 + half the drop of P_p."""
    if mode == "level":
        r = 1.0 - after.pain
    else:
        r = 0.5 + 0.5 * (before.pain - after.pain)
    return min(1.0, max(0.0, r))


def readings(obs: Observation) -> np.ndarray:
    """Availabilities then primitive pains of ``obs``, clipped to [0, 1] (float64)."""
    return np.clip(np.array(obs.availability + obs.pains, dtype=float), 0.0, 1.0)


def state_key(obs: Observation, *, bins: int) -> bytes:
    """The discretised state: each reading in ``bins`` equal-width bins over [0, 1], as bytes.

    Bin i holds [i / bins, (i + 1) / bins); readings outside [0, 1] fall in the end bins. The key
    is the int16 bin indices' bytes.
    """
    x = np.array(obs.availability + obs.pains, dtype=float)
    x *= bins
    return np.minimum(np.maximum(x, 0.0), bins - 1).astype(np.int16).tobytes()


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


class VisibleActions:
    """Sorted visible action ids per graded stage, built once per stage."""

    __slots__ = ("_by_stage",)

    def __init__(self) -> None:
        self._by_stage: dict[int, np.ndarray] = {}

    def __call__(self, vis: Visibility) -> np.ndarray:
        arr = self._by_stage.get(vis.stage)
        if arr is None:
            arr = self._by_stage[vis.stage] = np.sort(np.asarray(vis.actions, dtype=np.int64))
        return arr


#: Largest action count for which a tabular learner keeps a full row per state (8 bytes an
#: action: 32 KB a row); above it a row holds only the values it was given (:class:`SparseRow`).
#: paper-18 has 324 actions; a 1,000-level chain has 10^6, where full rows took gigabytes.
DENSE_ROW_MAX = 4096


class SparseRow:
    """A row of Q values over every action id holding only the values set; the rest ``initial``.

    Indexing is a dense row's: ``row[a]`` a value, ``row[a] = v``, and ``row[actions]`` (an
    array of sorted, distinct action ids) the values of those actions as an array, so the
    learners use either kind unchanged and compute the same numbers.
    """

    __slots__ = ("initial", "values")

    def __init__(self, initial: float) -> None:
        self.initial = initial
        self.values: dict[int, float] = {}

    def __getitem__(self, index: int | np.integer | np.ndarray) -> Any:
        if isinstance(index, np.ndarray):
            return self.over(index)
        return self.values.get(int(index), self.initial)

    def __setitem__(self, index: int | np.integer, value: float) -> None:
        self.values[int(index)] = value

    def over(self, actions: np.ndarray) -> np.ndarray:
        """The values of ``actions`` (sorted, distinct ids): stored ones, else ``initial``."""
        q = np.full(len(actions), self.initial)
        values = self.values
        if values:
            keys = np.fromiter(values.keys(), dtype=np.int64, count=len(values))
            vals = np.fromiter(values.values(), dtype=float, count=len(values))
            pos = np.searchsorted(actions, keys)
            inside = pos < len(actions)
            inside[inside] = actions[pos[inside]] == keys[inside]
            q[pos[inside]] = vals[inside]
        return q


def q_row(n_actions: int, initial: float) -> np.ndarray | SparseRow:
    """A new state's row: a full array for up to :data:`DENSE_ROW_MAX` actions, else sparse."""
    if n_actions <= DENSE_ROW_MAX:
        return np.full(n_actions, initial)
    return SparseRow(initial)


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


def top_candidates(
    knowledge: Knowledge, actions: np.ndarray, q: np.ndarray, n: int
) -> tuple[tuple[str, float], ...]:
    """The ``n`` best visible actions with their values, best first (stable among ties)."""
    top = np.argsort(-q, kind="stable")[:n]
    return tuple((knowledge.label(int(actions[i])), float(q[i])) for i in top)


def rl_event(
    *,
    reason: Reason,
    q_values: tuple[tuple[str, float], ...],
    td_error: float,
    epsilon: float,
    reward: float,
    learned: tuple[Learned, ...] = (),
    categories: int | None = None,
    extra: Mapping[str, Any] | None = None,
) -> StepEvent:
    """What an RL learner alone knows of its step: the decision, values, TD error; epsilon and
    the reward in ``extra``. The runner fills the envelope (step, agent, action, outcome)."""
    return StepEvent(
        reason=reason,
        learned=learned,
        q_values=q_values,
        td_error=float(td_error),
        categories=categories,
        extra={**(extra or {}), "epsilon": epsilon, "reward": reward},
    )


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
    "DENSE_ROW_MAX",
    "RewardMode",
    "SparseRow",
    "VisibleActions",
    "epsilon_greedy",
    "greedy_index",
    "q_row",
    "readings",
    "reward",
    "rl_event",
    "state_key",
    "top_candidates",
]
