"""The backward planner on integer indices: the same rule as :func:`plan_backward`, per step fast.

The ML agent plans every step, so it keeps its concept graph's serving and consuming edges as
lists of ints next to the networkx graph. Targets are ints: primitive pain ``i`` is ``i``, resource
``c`` is ``n_pains + c``; goals are action ids. Weights are read from the very edge-data dicts
networkx stores, so the graph of record and the index never disagree.
"""

from __future__ import annotations

from collections.abc import Sequence


class GoalIndex:
    """Which goals serve each target (relieve a pain / restore a resource) and what they consume."""

    def __init__(
        self, *, n_pains: int, goal_ranks: Sequence[int], resource_ranks: Sequence[int]
    ) -> None:
        self.n_pains = n_pains
        self.serves: list[list[tuple[int, dict]]] = [
            [] for _ in range(n_pains + len(resource_ranks))
        ]
        # Per goal, only for goals that consume something (10^6 goals at 1,000 levels).
        self.consumes: dict[int, list[int]] = _Consumes()
        # Ties go to the smaller node id, as in plan_backward: ranks are sorted-id positions
        # (any sequence with that order; the ML agent's is computed, not stored).
        self._rank = goal_ranks
        self._res_rank = list(resource_ranks)

    def add_serves(self, goal: int, target: int, data: dict) -> None:
        self.serves[target].append((goal, data))

    def add_consumes(self, goal: int, resource: int) -> None:
        uses = self.consumes.setdefault(goal, [])
        if resource not in uses:
            uses.append(resource)

    def candidates(
        self, target: int, *, availability: Sequence[float], can_do: Sequence[bool]
    ) -> list[tuple[int, float]]:
        """Every goal that can serve ``target`` now, with the score :meth:`plan` ranks it by
        (its weight times the availability of what it consumes), best first: the first is the
        one :meth:`plan` picks (ties go to the smaller node id)."""
        scored: list[tuple[int, float]] = []
        for goal, data in self.serves[target]:
            if not can_do[goal]:
                continue
            score = data["weight"]
            for c in self.consumes[goal]:
                score *= availability[c]
            scored.append((goal, score))
        rank = self._rank
        scored.sort(key=lambda gs: (-gs[1], rank[gs[0]]))
        return scored

    def plan(
        self,
        target: int,
        *,
        availability: Sequence[float],
        can_do: Sequence[bool],
        scarce: float,
    ) -> list[int]:
        """Goals from the one serving ``target`` down to the one to do now; [] when none serves.

        ``availability`` is f_c per resource index (1.0 for a resource not visible: plentiful),
        ``can_do`` is per action id.
        """
        n_pains, serves, consumes = self.n_pains, self.serves, self.consumes
        rank, res_rank = self._rank, self._res_rank
        goals: list[int] = []
        seen_targets = {target}
        while True:
            best = -1
            best_score = -1.0
            for goal, data in serves[target]:
                if not can_do[goal] or goal in goals:
                    continue
                score = data["weight"]
                for c in consumes[goal]:
                    score *= availability[c]
                if score > best_score or (score == best_score and rank[goal] < rank[best]):
                    best, best_score = goal, score
            if best < 0:
                return goals
            goals.append(best)
            worst = -1
            worst_f = 2.0
            for c in consumes[best]:
                f = availability[c]
                t = n_pains + c
                if f >= scarce or t in seen_targets or not serves[t]:
                    continue
                if f < worst_f or (f == worst_f and res_rank[c] < res_rank[worst]):
                    worst, worst_f = c, f
            if worst < 0:
                return goals
            target = n_pains + worst
            seen_targets.add(target)


class _Consumes(dict[int, list[int]]):
    """goal -> the resources it consumes; a goal without any reads as an empty tuple."""

    def __missing__(self, goal: int) -> list[int]:
        return ()  # type: ignore[return-value]
