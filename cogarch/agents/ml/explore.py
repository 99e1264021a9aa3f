"""Exploration and curiosity: which pair to try when no known goal serves, or nothing hurts.

Both work in *passes* over the visible pairs in an order drawn from the agent's generator:
every pair is tried once before any is tried again, and pairs that became visible in a new
stage go first (untried pairs first). Exploring for a target keeps one pass per target and
skips pairs already known to serve it. Curiosity is driven by learning progress: it keeps
making passes while they teach the agent something new (a node, an edge, an abstract pain) and
is bored after ``boredom_passes`` passes in a row that taught nothing, until the agent learns
something new otherwise. A new stage renews its interest in everything: old pairs may behave
differently now that more of the world is visible.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np


class Explorer:
    """Per-target exploration passes and the per-stage curiosity budget."""

    def __init__(self, *, rng: np.random.Generator, boredom_passes: float) -> None:
        self._rng = rng
        self._boredom = boredom_passes
        self._visible: list[int] = []
        self._newest: list[int] = []  # pairs that appeared with the latest stage
        self._queues: dict[int, list[int]] = {}
        self._curious: list[int] = []
        # Passes in a row that taught nothing; bored at _boredom (math.inf: never bored).
        self._barren: float = boredom_passes
        self._facts_at_pass = -1

    def _shuffled(self, actions: Sequence[int]) -> list[int]:
        if not actions:
            return []
        return [actions[i] for i in self._rng.permutation(len(actions))]

    def on_stage(self, actions: Sequence[int]) -> None:
        """The visible pairs are now ``actions`` (a superset of before)."""
        old = set(self._visible)
        new = [a for a in actions if a not in old]
        self._visible = list(actions)
        self._newest = new
        for queue in self._queues.values():
            queue.extend(self._shuffled(new))  # popped from the end: new pairs first
        if self._boredom > 0:
            self._curious = self._shuffled([a for a in actions if a in old]) + self._shuffled(new)
            self._barren = 0
            self._facts_at_pass = -1

    def explore(self, target: int, serves: Callable[[int], bool]) -> int:
        """A pair to try for ``target``; ``serves(a)`` says a pair is already known to serve it."""
        queue = self._queues.get(target)
        if queue is None:
            newest = set(self._newest)
            queue = self._queues[target] = self._shuffled(
                [a for a in self._visible if a not in newest]) + self._shuffled(self._newest)
        while True:
            while queue:
                action = queue.pop()
                if not serves(action):
                    return action
            fresh = self._shuffled([a for a in self._visible if not serves(a)])
            if not fresh:  # every visible pair already serves it: nothing new to find
                return self._visible[int(self._rng.integers(len(self._visible)))]
            queue.extend(fresh)

    def curious(self, facts: int) -> int | None:
        """The next pair curiosity wants to try, or None when it is bored.

        ``facts`` counts what the agent has learned so far (nodes, edges, abstract pains); a pass
        that ends with the same count as it started with is barren. A bored agent wakes up as
        soon as the count grows (it learned something while serving its pains).
        """
        if not self._curious:
            if self._facts_at_pass >= 0:
                self._barren = 0 if facts > self._facts_at_pass else self._barren + 1
                self._facts_at_pass = facts
            if self._barren >= self._boredom:
                return None
            self._facts_at_pass = facts
            self._curious = self._shuffled(self._visible)
        elif self._facts_at_pass < 0:
            self._facts_at_pass = facts
        return self._curious.pop()
