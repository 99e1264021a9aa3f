"""Tabular Q-learning: the textbook baseline under the same interface as TD-FALCON.

The state is each resource's availability and each primitive pain, discretised into ``bins``
equal-width bins over [0, 1] (availability 0 where not visible gets bin 0); the table maps a
state key to a row of Q values over every (sensor, motor) pair, invisible pairs masked. Reward,
exploration schedule and events are the TD-FALCON agent's, so the two compare directly.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from cogarch.agents.base import AgentParams
from cogarch.agents.falcon.encoding import reward
from cogarch.events import EventSink, Reason, StepEvent
from cogarch.world import Knowledge, Observation, Visibility


class QParams(AgentParams):
    bins: int = Field(default=5, ge=1, le=1000, description="Bins per availability / pain reading.")
    alpha: float = Field(default=0.5, gt=0.0, le=1.0, description="Learning rate.")
    discount: float = Field(default=0.9, ge=0.0, lt=1.0, description="Discount gamma.")
    initial_q: float | None = Field(
        default=None,
        description="Q of a pair never updated; default 1 / (1 - discount), the largest return "
        "(optimistic, so every visible pair is tried in each state).",
    )
    rule: Literal["q", "sarsa"] = Field(default="q", description="Q-learning or SARSA.")
    epsilon: float = Field(default=0.5, ge=0.0, le=1.0, description="Initial exploration rate.")
    epsilon_decay: float = Field(default=0.0005, ge=0.0, description="Decrease per step.")
    epsilon_min: float = Field(default=0.005, ge=0.0, le=1.0, description="Floor of epsilon.")
    reward: Literal["level", "change"] = Field(
        default="level", description="As TD-FALCON: 1 - P_p, or 0.5 + half the drop of P_p."
    )
    top_q: int = Field(default=5, ge=1, le=50, description="Candidates listed in trace events.")


class QLearningAgent:
    name = "q"

    def __init__(self, params: QParams | None = None) -> None:
        self.params = params or QParams()

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        self._k, self._rng, self._emit = knowledge, rng, emit
        self.table: dict[bytes, np.ndarray] = {}
        p = self.params
        self._q0 = 1.0 / (1.0 - p.discount) if p.initial_q is None else p.initial_q
        self.steps = 0
        self._actions: dict[int, np.ndarray] = {}
        self._pending: int | None = None
        self._reason: Reason = "explore"
        self._shown: tuple[tuple[str, float], ...] = ()

    @property
    def epsilon(self) -> float:
        p = self.params
        return max(p.epsilon_min, p.epsilon - p.epsilon_decay * self.steps)

    def key(self, obs: Observation) -> bytes:
        """The discretised state: one bin index per availability and pain."""
        b = self.params.bins
        raw = np.clip(np.array(obs.availability + obs.pains), 0.0, 1.0)
        return np.minimum((raw * b).astype(np.int16), b - 1).tobytes()

    def _row(self, key: bytes) -> np.ndarray:
        row = self.table.get(key)
        if row is None:
            row = self.table[key] = np.full(self._k.n_actions, self._q0)
        return row

    def _valid(self, vis: Visibility) -> np.ndarray:
        arr = self._actions.get(vis.stage)
        if arr is None:
            arr = self._actions[vis.stage] = np.sort(np.asarray(vis.actions, dtype=np.int64))
        return arr

    def _choose(self, obs: Observation) -> tuple[int, Reason]:
        actions = self._valid(obs.visible)
        q = self._row(self.key(obs))[actions]
        if self._emit is not None:
            top = np.argsort(-q, kind="stable")[: self.params.top_q]
            self._shown = tuple((self._k.label(int(actions[i])), float(q[i])) for i in top)
        if self._rng.random() < self.epsilon:
            return int(actions[int(self._rng.integers(len(actions)))]), "explore"
        ties = np.flatnonzero(q == q.max())
        i = ties[0] if len(ties) == 1 else ties[int(self._rng.integers(len(ties)))]
        return int(actions[i]), "exploit"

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
        row_next = self._row(self.key(after))
        if p.rule == "sarsa":
            a_next, reason = self._choose(after)
            q_next = float(row_next[a_next])
        else:
            q_next = float(row_next[self._valid(after.visible)].max())
        row = self._row(self.key(before))
        td = r + p.discount * q_next - row[action]
        row[action] += p.alpha * td
        if p.rule == "sarsa":
            self._pending, self._reason = a_next, reason
        if self._emit is not None:
            self._emit(
                StepEvent(
                    reason=reason_now,
                    q_values=shown,
                    td_error=float(td),
                    extra={"states": len(self.table), "epsilon": self.epsilon, "reward": r},
                )
            )
