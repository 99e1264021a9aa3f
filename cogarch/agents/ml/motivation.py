"""The motivation layer: primitive pains, the agent's own abstract pains, winner-take-all.

Primitive pains come from the observation. An abstract pain exists for a resource once a goal
that reduced a pain consumed that resource; its value is ``P_c = b_c * (1 - f_c)`` (our choice,
reference section 4), zero while c is not visible (an unintroduced resource is plentiful). The
bias ``b_c = bias_max * (1 - exp(-(importance_c + difficulty_weight * difficulty_c) / bias_scale))``
grows with how often c was used to reduce a pain (importance) and how often getting it failed
(difficulty). The winner is the largest pain at or above its threshold; none wins when all are
below (the agent is then curious).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from cogarch.agents.ml.params import MLParams

NO_WINNER = -1


class Motivation:
    """Pain values and the winner. Winners use the memory's target ints (pain i, or P + c)."""

    def __init__(self, *, thresholds: Sequence[float], n_resources: int, params: MLParams) -> None:
        self.params = params
        self.thresholds = list(thresholds)
        self.n_pains = len(self.thresholds)
        self.has_abstract = [False] * n_resources
        self.abstract: list[int] = []  # resource indices with an abstract pain, in creation order
        self.bias = [0.0] * n_resources
        self.importance = [0] * n_resources
        self.difficulty = [0] * n_resources

    def create(self, resource: int) -> None:
        if not self.has_abstract[resource]:
            self.has_abstract[resource] = True
            self.abstract.append(resource)

    def used(self, resource: int) -> float:
        """One use of ``resource`` that reduced a pain; returns the new bias."""
        self.importance[resource] += 1
        return self._rebias(resource)

    def failed(self, resource: int) -> float:
        """One failed attempt to get ``resource``; returns the new bias."""
        self.difficulty[resource] += 1
        return self._rebias(resource)

    def _rebias(self, c: int) -> float:
        p = self.params
        drive = self.importance[c] + p.difficulty_weight * self.difficulty[c]
        self.bias[c] = p.bias_max * (1.0 - math.exp(-drive / p.bias_scale))
        return self.bias[c]

    def abstract_value(self, resource: int, availability: Sequence[float]) -> float:
        """P_c from the agent's view of f_c (1.0 where not visible)."""
        return self.bias[resource] * (1.0 - availability[resource])

    def winner(self, pains: Sequence[float], availability: Sequence[float]) -> int:
        """The strongest pain at or above its threshold, or NO_WINNER (ties: the earlier)."""
        best, best_value = NO_WINNER, -1.0
        for i, value in enumerate(pains):
            if value >= self.thresholds[i] and value > best_value:
                best, best_value = i, value
        abstract = self.abstract
        if abstract:
            # Only the strongest abstract pain can win; ties go to the earlier-created one.
            bias = self.bias
            values = [bias[c] * (1.0 - availability[c]) for c in abstract]
            value = max(values)
            if value > best_value and value > 0.0 and value >= self.params.abstract_threshold:
                best = self.n_pains + abstract[values.index(value)]
        return best

    def strongest_primitive(self, pains: Sequence[float]) -> int:
        """The largest primitive pain regardless of threshold (ties: the earlier)."""
        best, best_value = 0, -1.0
        for i, value in enumerate(pains):
            if value > best_value:
                best, best_value = i, value
        return best
