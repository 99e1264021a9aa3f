"""The random agent: uniform over the visible pairs. Its pain is a scenario's ceiling."""

from __future__ import annotations

import numpy as np

from cogarch.agents.base import NoParams
from cogarch.events import EventSink, StepEvent
from cogarch.world import Knowledge, Observation


class RandomAgent:
    name = "random"

    def __init__(self, params: NoParams | None = None) -> None:
        self.params = params or NoParams()

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        self._k, self._rng, self._emit = knowledge, rng, emit

    def act(self, observation: Observation) -> int:
        actions = observation.visible.actions
        return actions[int(self._rng.integers(len(actions)))]

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        if self._emit is not None:
            self._emit(
                StepEvent(
                    reason="random",
                )
            )
