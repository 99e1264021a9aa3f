"""Exploration and curiosity: which pair to try when no known goal serves, or nothing hurts.

Both work in *passes* over the visible pairs in an order drawn from the agent's generator:
every pair is tried once before any is tried again, and pairs that became visible in a new
stage go first (untried pairs first). Exploring for a target keeps one pass per target and
skips pairs already known to serve it. Curiosity is driven by learning progress: it keeps
making passes while they teach the agent something new (a node, an edge, an abstract pain) and
is bored after ``boredom_passes`` passes in a row that taught nothing, until the agent learns
something new otherwise. A new stage renews its interest in everything: old pairs may behave
differently now that more of the world is visible.

In the paper's worlds the visible pairs only grow. In a world whose view moves (Crafter: the
kinds of things in the player's local view), pairs also leave it; a pass then still holds
pairs that are no longer visible, and both skip them when they come up (trying one would
spend an action on a pair that does nothing now). A pair that comes back is new again.
"""

from __future__ import annotations

from collections.abc import Container, Sequence

import numpy as np

#: No pair serves the target yet: the usual case while exploring, checked without a set.
NOTHING: frozenset[int] = frozenset()


class Pass:
    """A stack of pairs to try, popped from the end; ``extend`` puts pairs on top (popped first).

    Held as int64 array segments with a fill count, as a list is used here (``pop``, ``extend``,
    truth value) but without a Python int per pair: at 10^6 pairs a pass is 8 MB, and building
    it is a numpy gather, not a loop touching a million int objects in random order.
    """

    __slots__ = ("_segments", "_top")

    def __init__(self) -> None:
        self._segments: list[np.ndarray] = []
        self._top = 0  # pairs left in the last segment

    def __bool__(self) -> bool:
        return self._top > 0 or len(self._segments) > 1

    def __len__(self) -> int:
        return sum(len(x) for x in self._segments[:-1]) + self._top

    def extend(self, pairs: np.ndarray) -> None:
        if len(pairs) == 0:
            return
        if self._segments:
            self._segments[-1] = self._segments[-1][: self._top]
            if len(self._segments[-1]) == 0:
                self._segments.pop()
        self._segments.append(pairs)
        self._top = len(pairs)

    def pop(self) -> int:
        while self._top == 0:
            self._segments.pop()  # IndexError when empty, as list.pop
            self._top = len(self._segments[-1]) if self._segments else 0
            if not self._segments:
                raise IndexError("pop from an empty pass")
        self._top -= 1
        return int(self._segments[-1][self._top])

    def pop_skipping(self, skip: Container[int]) -> int:
        """Pop pairs until one not in ``skip`` and return it; -1 when the pass runs out.

        The same pops as ``while self: a = self.pop(); if a not in skip: return a``, in one call
        (the explorer's per-step path): an exhausted pass keeps its last, empty segment, as that
        loop leaves it.
        """
        segs = self._segments
        top = self._top
        while True:
            if top == 0:
                if len(segs) <= 1:
                    self._top = 0
                    return -1
                segs.pop()
                top = len(segs[-1])
                continue
            top -= 1
            action = int(segs[-1][top])
            if action not in skip:
                self._top = top
                return action


def _ids(actions: Sequence[int] | np.ndarray) -> np.ndarray:
    return np.asarray(actions, dtype=np.int64)


class _Unseen:
    """The pairs to skip in a world whose view shrinks: those in ``skip``, and those no longer
    visible."""

    __slots__ = ("_skip", "_visible")

    def __init__(self, skip: Container[int], visible: set[int]) -> None:
        self._skip, self._visible = skip, visible

    def __contains__(self, action: object) -> bool:
        return action not in self._visible or action in self._skip


class Explorer:
    """Per-target exploration passes and the per-stage curiosity budget."""

    def __init__(
        self, *, rng: np.random.Generator, boredom_passes: float, keep_pass: bool = False
    ) -> None:
        self._rng = rng
        self._boredom = boredom_passes
        # explore: context -- a new stage puts its pairs on top of the unfinished pass instead
        # of starting a new one (see on_stage).
        self._keep_pass = keep_pass
        self._visible = np.empty(0, dtype=np.int64)
        self._newest = np.empty(0, dtype=np.int64)  # pairs that appeared with the latest stage
        self._first = np.empty(0, dtype=np.int64)  # of those, the ones to try first (context)
        self._queues: dict[int, Pass] = {}
        self._curious = Pass()
        # Passes in a row that taught nothing; bored at _boredom (math.inf: never bored).
        self._barren: float = boredom_passes
        self._facts_at_pass = -1
        # Set once a stage hid pairs that were visible (a moving view): from then on the
        # visible pairs as a set, which the passes' pops check (never built where views only
        # grow, so the paper's worlds, up to 10^6 pairs, pay nothing for it).
        self._visible_set: set[int] | None = None

    def _shuffled(self, actions: np.ndarray) -> np.ndarray:
        # ``permutation(x)`` shuffles a copy of x with the swaps ``permutation(len(x))`` makes
        # (the draws depend on the length only), so it equals ``x[permutation(len(x))]`` bit for
        # bit, with the same draws, without a second pass over 8 MB at 10^6 pairs.
        if len(actions) == 0:
            return actions
        return self._rng.permutation(actions)

    def _pass(self, *parts: np.ndarray) -> Pass:
        queue = Pass()
        for part in parts:
            queue.extend(part)
        return queue

    def on_stage(
        self, actions: Sequence[int] | np.ndarray, *, first: Sequence[int] = ()
    ) -> None:
        """The visible pairs are now ``actions`` (in the paper's worlds a superset of before;
        where the view moves, pairs may also have left it).

        ``first`` (``explore: context`` only) are new pairs to try before the other new ones:
        the agent passes the pairs whose sensor and motor both appeared in this stage.
        """
        acts, old = _ids(actions), self._visible
        if len(old):
            in_old = np.isin(acts, old)
            new, kept = acts[~in_old], acts[in_old]
            if self._visible_set is None and len(kept) < len(old):  # some pairs left the view
                self._visible_set = set()
        else:  # the first stage: every pair is new (no masks over 10^6 pairs)
            new, kept = acts, acts[:0]
        self._visible = acts
        if self._visible_set is not None:
            self._visible_set = set(acts.tolist())
        self._newest = new
        if self._keep_pass:
            self._stage_context(new, _ids(first))
            return
        for queue in self._queues.values():
            queue.extend(self._shuffled(new))  # popped from the end: new pairs first
        if self._boredom > 0:
            kept = self._shuffled(kept)
            self._curious = self._pass(kept, self._shuffled(new))
            self._barren = 0
            self._facts_at_pass = -1

    def _stage_context(self, new: np.ndarray, first: np.ndarray) -> None:
        """``explore: context``: the stage's new pairs go on top of every pass, ``first`` on top
        of them; the pairs a pass had not reached yet stay where they were, above the pairs it
        had tried. A new pass over everything starts only when this one runs out (rebuilding it
        would bury the untried pairs of the previous stage among all the old ones)."""
        self._first = first
        parts: list[np.ndarray] = [self._shuffled(new)]
        if len(first):
            parts = [self._shuffled(new[~np.isin(new, first)]), self._shuffled(first)]
        for queue in self._queues.values():
            for part in parts:
                queue.extend(part)
        if self._boredom > 0:
            for part in parts:
                self._curious.extend(part)
            self._barren = 0
            self._facts_at_pass = -1

    def explore(self, target: int, serves: Container[int] = NOTHING) -> int:
        """A pair to try for ``target``; ``serves`` holds the pairs already known to serve it."""
        queue = self._queues.get(target)
        if queue is None:
            if len(self._newest) == len(self._visible):  # one stage so far: all are newest
                older = self._visible[:0]
            else:
                older = self._visible[~np.isin(self._visible, self._newest)]
            first = self._shuffled(older)
            if len(self._first):  # explore: context
                newest = self._newest[~np.isin(self._newest, self._first)]
                queue = self._queues[target] = self._pass(
                    first, self._shuffled(newest), self._shuffled(self._first)
                )
            else:
                queue = self._queues[target] = self._pass(first, self._shuffled(self._newest))
        skip = serves if self._visible_set is None else _Unseen(serves, self._visible_set)
        while True:
            action = queue.pop_skipping(skip)
            if action >= 0:
                return action
            fresh = self._shuffled(
                _ids([a for a in self._visible.tolist() if a not in serves])
            )
            if len(fresh) == 0:  # every visible pair already serves it: nothing new to find
                return int(self._visible[int(self._rng.integers(len(self._visible)))])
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
            self._curious = self._pass(self._shuffled(self._visible))
        elif self._facts_at_pass < 0:
            self._facts_at_pass = facts
        if self._visible_set is None:
            return self._curious.pop()
        action = self._curious.pop_skipping(_Unseen(NOTHING, self._visible_set))
        # every pair left in the pass has left the view: the pass has ended
        return action if action >= 0 else self.curious(facts)
