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
from typing import Any

from cogarch.agents.ml.memory import ConceptMemory
from cogarch.agents.ml.params import MLParams

NO_WINNER = -1


class Motivation:
    """Pain values and the winner. Winners use the memory's target ints (pain i, or P + c).

    The abstract pains, their order and their biases are read from the memory (the graph is
    where they live); motivation only computes values and picks the winner.
    """

    def __init__(
        self, *, thresholds: Sequence[float], memory: ConceptMemory, params: MLParams
    ) -> None:
        self.params = params
        self.thresholds = list(thresholds)
        self.n_pains = len(self.thresholds)
        self._memory = memory

    @property
    def abstract(self) -> list[int]:
        """Resource indices with an abstract pain, in creation order."""
        return self._memory.abstract_order

    def bias_of(self, importance: int, difficulty: int) -> float:
        """``b_c`` for these counts: bounded by ``bias_max``, growing with both."""
        p = self.params
        drive = importance + p.difficulty_weight * difficulty
        return p.bias_max * (1.0 - math.exp(-drive / p.bias_scale))

    def bias(self, resource: int) -> float:
        """The abstract pain's current bias (0 before it exists)."""
        node = self._memory.abstract_nodes[resource]
        return 0.0 if node is None else float(node["bias"])

    def abstract_value(self, resource: int, availability: Sequence[float]) -> float:
        """P_c from the agent's view of f_c (1.0 where not visible)."""
        return self.bias(resource) * (1.0 - availability[resource])

    def strongest_abstract(self, availability: Sequence[float]) -> tuple[float, int]:
        """(P_c, c) of the strongest abstract pain, ties to the earlier-created; (-1.0, -1) with
        none. It reads only f_c and the biases, so a caller may keep it while neither changes."""
        abstract = self._memory.abstract_order
        if not abstract:
            return -1.0, -1
        nodes: list[Any] = self._memory.abstract_nodes  # each one in ``abstract`` exists
        values = [nodes[c]["bias"] * (1.0 - availability[c]) for c in abstract]
        value = max(values)
        return value, abstract[values.index(value)]

    def winner(
        self,
        pains: Sequence[float],
        availability: Sequence[float],
        strongest: tuple[float, int] | None = None,
    ) -> int:
        """The strongest pain at or above its threshold, or NO_WINNER (ties: the earlier).

        ``strongest`` is :meth:`strongest_abstract` of ``availability`` if the caller has it.
        """
        best, best_value = NO_WINNER, -1.0
        for i, value in enumerate(pains):
            if value >= self.thresholds[i] and value > best_value:
                best, best_value = i, value
        # Only the strongest abstract pain can win; ties go to the earlier-created one.
        value, c = self.strongest_abstract(availability) if strongest is None else strongest
        threshold = self.params.abstract_threshold
        if c >= 0 and value > best_value and value > 0.0 and value >= threshold:
            best = self.n_pains + c
        return best

    def strongest_primitive(self, pains: Sequence[float]) -> int:
        """The largest primitive pain regardless of threshold (ties: the earlier)."""
        best, best_value = 0, -1.0
        for i, value in enumerate(pains):
            if value > best_value:
                best, best_value = i, value
        return best
