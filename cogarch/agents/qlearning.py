"""Tabular Q-learning: the textbook baseline under the same interface as TD-FALCON.

The state is each resource's availability and each primitive pain over its cap, discretised into
``bins`` equal-width bins over [0, 1] (availability 0 where not visible gets bin 0); ``readings``
chooses which of them make the state (:class:`cogarch.rl.StateEncoding`, default all). The table
maps a state key to a row of Q values over every (sensor, motor) pair, invisible pairs masked.
Reward, exploration schedule and events are the ones every RL learner shares (:mod:`cogarch.rl`),
so the learners compare directly.
"""

from __future__ import annotations

from collections.abc import Mapping

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from cogarch.agents import search
from cogarch.agents.base import AgentParams
from cogarch.agents.reinforcement import SparseRow
from cogarch.rl import (
    EPSILON_FLOOR,
    EPSILON_START,
    EXPLORE_FRACTION,
    Bins,
    Discount,
    Epsilon,
    EpsilonDecay,
    EpsilonMin,
    EpsilonSchedule,
    ExploreFraction,
    PainBins,
    PainScaleField,
    Readings,
    Reward,
    StateEncoding,
    TopQ,
    reward,
    rl_event,
    top_candidates,
)
from cogarch.agents.tabular import StageActions, StateKeys, choose, tabular_row, visible_max
from cogarch.events import EventSink, Reason
from cogarch.world import Knowledge, Observation

#: The defaults before the saturated contest (issue 28), every field pinned, so ``q@untuned``
#: repeats runs at them bit for bit whatever the defaults become.
Q_UNTUNED: dict[str, Any] = {
    "bins": 5, "readings": "all", "pain_bins": None, "pain_scale": "reach", "alpha": 0.5,
    "discount": 0.9, "initial_q": None, "rule": "q", "epsilon": 0.5, "explore_fraction": 0.5,
    "epsilon_decay": None, "epsilon_min": 0.005, "reward": "level", "top_q": 5,
}
#: ``default`` is what ``q`` runs with: the fields' own defaults, overlaid by this entry's
#: values (empty today). Making another setting the default is this one entry; the other
#: presets pin every field, so they do not move with it. cogarch-0.1: 0.1's schedule (epsilon
#: falling 0.0005 per step, floor at step 990) and reward (1 - P_p clipped to [0, 1]).
Q_PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "untuned": Q_UNTUNED,
    "cogarch-0.1": {**Q_UNTUNED, "epsilon_decay": 0.0005, "reward": "clipped"},
}


class QParams(AgentParams):
    """Tabular learner's parameters; ``preset`` names defaults that explicit fields override."""

    PRESETS: ClassVar[Mapping[str, Mapping[str, Any]]] = Q_PRESETS

    preset: Literal["default", "untuned", "cogarch-0.1"] = Field(
        default="default",
        description="Named defaults: default, untuned (the defaults before the saturated "
        "contest, every field pinned) or cogarch-0.1 (those with epsilon falling 0.0005 per "
        "step and the reward clipped).",
    )
    bins: Bins = 5
    readings: Readings = "all"
    pain_bins: PainBins = None
    pain_scale: PainScaleField = "reach"
    alpha: float = Field(default=0.5, gt=0.0, le=1.0, description="Learning rate.")
    discount: Discount = 0.9
    initial_q: float | None = Field(
        default=None,
        description="Q of a pair never updated; default 1 / (1 - discount), the largest return "
        "(optimistic, so every visible pair is tried in each state).",
    )
    rule: Literal["q", "sarsa"] = Field(default="q", description="Q-learning or SARSA.")
    epsilon: Epsilon = EPSILON_START
    explore_fraction: ExploreFraction = EXPLORE_FRACTION
    epsilon_decay: EpsilonDecay = None
    epsilon_min: EpsilonMin = EPSILON_FLOOR
    reward: Reward = "level"
    top_q: TopQ = 5

    #: What ``cogarch tune q`` searches (:mod:`cogarch.agents.search`).
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.BINS,
        search.READINGS,
        search.PAIN_BINS,
        search.FloatRange(
            "alpha", 0.05, 1.0, log=True,
            why="The model's upper bound is 1 (the last sample replaces the estimate); below "
            "0.05 a pair updated a handful of times in a run barely leaves its initial value. "
            "Log scale: what matters is the order of magnitude.",
        ),
        search.DISCOUNT,
        search.EXPLORE,
        search.INITIAL_Q,
    )


class QLearningAgent:
    name = "q"

    def __init__(self, params: QParams | None = None) -> None:
        self.params = params or QParams()

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        self._k, self._rng, self._emit = knowledge, rng, emit
        # a row per state: full, or at 1,000 levels (10^6 actions) only the values learned
        self.table: dict[bytes, np.ndarray | SparseRow] = {}
        p = self.params
        self._q0 = 1.0 / (1.0 - p.discount) if p.initial_q is None else p.initial_q
        self._sarsa = p.rule == "sarsa"
        self.steps = 0
        self.schedule = EpsilonSchedule.of(p, horizon=knowledge.steps)
        self._valid = StageActions()
        self._keys = StateKeys(
            StateEncoding.of(knowledge, bins=p.bins, readings=p.readings, pain_bins=p.pain_bins,
                             pain_scale=p.pain_scale)
        )
        # The rows of the last two observations asked for (a step asks for before's and
        # after's, and the next step's before is this one's after): a row never leaves the
        # table, so a remembered row is the one a lookup would find.
        self._rows: list[tuple[Observation, np.ndarray | SparseRow]] = []
        self._pending: int | None = None
        self._reason: Reason = "explore"
        self._shown: tuple[tuple[str, float], ...] = ()

    @property
    def epsilon(self) -> float:
        return self.schedule(self.steps)

    def key(self, obs: Observation) -> bytes:
        """The discretised state: one bin index per reading (:class:`~cogarch.rl.StateEncoding`)."""
        return self._keys(obs)

    def _row(self, obs: Observation) -> np.ndarray | SparseRow:
        """The row of ``obs``'s state (created at the initial value the first time)."""
        rows = self._rows
        for seen, row in rows:
            if seen is obs:
                return row
        key = self._keys(obs)
        found = self.table.get(key)
        if found is None:
            found = self.table[key] = tabular_row(self._k.n_actions, self._q0)
        self._rows = [rows[-1], (obs, found)] if rows else [(obs, found)]
        return found

    def _choose(self, obs: Observation) -> tuple[int, Reason]:
        actions, mask = self._valid(obs.visible)
        row = self._row(obs)
        if self._emit is not None:
            self._shown = top_candidates(self._k, actions, row[actions], self.params.top_q)
        return choose(row, actions, mask, epsilon=self.schedule(self.steps), rng=self._rng)

    def act(self, observation: Observation) -> int:
        if self._pending is not None:
            a, self._pending = self._pending, None
        else:
            a, self._reason = self._choose(observation)
        self.steps += 1
        return a

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        p = self.params
        reason_now, shown = self._reason, self._shown  # of this step's decision
        r = reward(before, after, p.reward)
        row_next = self._row(after)
        if self._sarsa:
            a_next, reason = self._choose(after)
            q_next = float(row_next[a_next])
        else:
            q_next = visible_max(row_next, *self._valid(after.visible))
        row = self._row(before)
        old = row[action]
        td = r + p.discount * q_next - old
        row[action] = old + p.alpha * td
        if self._sarsa:
            self._pending, self._reason = a_next, reason
        if self._emit is not None:
            self._emit(
                rl_event(
                    reason=reason_now,
                    q_values=shown,
                    td_error=td,
                    epsilon=self.epsilon,
                    reward=r,
                    extra={"states": len(self.table)},
                )
            )
