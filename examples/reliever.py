"""An agent of one's own, the smallest that learns: it remembers which pair relieved a pain.

Run it with ``cogarch run paper-6 --agent examples.reliever:Reliever`` (from the repository's
root folder; any importable ``package.module:Class`` works). docs/agents.md explains the
protocol it follows.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from cogarch.agents.base import AgentParams
from cogarch.events import EventSink, StepEvent
from cogarch.world import Knowledge, Observation


class RelieverParams(AgentParams):
    """Set in a scenario's ``agents.examples.reliever:Reliever`` block or with ``--set``."""

    explore: float = Field(default=0.1, ge=0.0, le=1.0, description="Chance of a random pair.")


class Reliever:
    """Acts on the pair that last relieved the strongest pain; otherwise tries a random one."""

    name = "reliever"
    Params = RelieverParams  # how cogarch finds the parameters of an agent given by its path

    def __init__(self, params: RelieverParams | None = None) -> None:
        self.params = params or RelieverParams()

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        self._rng, self._emit = rng, emit
        self._relief: dict[int, int] = {}  # pain index -> the pair that relieved it last
        self._why: str = "explore"

    def act(self, observation: Observation) -> int:
        visible = observation.visible.actions
        pain = max(range(len(observation.pains)), key=lambda i: observation.pains[i])
        known = self._relief.get(pain)
        if known in visible and self._rng.random() >= self.params.explore:
            self._why = "exploit"
            return known
        self._why = "explore"
        return visible[int(self._rng.integers(len(visible)))]

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        for pain, _amount in after.relieved:
            self._relief[pain] = action
        if self._emit is not None:  # optional: the runner fills step, action and outcome
            self._emit(StepEvent(reason=self._why))  # type: ignore[arg-type]
