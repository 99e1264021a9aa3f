"""Backward planning from a pain through a concept graph to a goal that can be done now.

From the target (a pain, or the resource an abstract pain is about) take the goals that relieve
or restore it, keep those that can be done now, and pick the best by ``weight x availability of
what the goal consumes or requires``. If that goal needs a resource that is scarce and some
known goal restores it, plan for that resource in turn. The chain ends at a goal whose inputs
are not scarce (or cannot be restored by anything known); that goal is the action.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import networkx as nx

_SERVES = ("relieves", "restores")


@dataclass(frozen=True, slots=True)
class Plan:
    """``target`` then goal nodes, each serving the one before; the last is done now."""

    target: str
    goals: tuple[str, ...]

    @property
    def action(self) -> str:
        return self.goals[-1]

    @property
    def chain(self) -> tuple[str, ...]:
        return (self.target, *self.goals)


def plan_target(graph: nx.DiGraph, node: str) -> str:
    """The node a plan for ``node`` must serve: an abstract pain is served via its resource."""
    data = graph.nodes[node]
    if data.get("kind") == "pain" and not data.get("primitive", True):
        return f"resource:{data['resource']}"
    return node


def plan_backward(
    graph: nx.DiGraph,
    pain: str,
    *,
    availability: Mapping[str, float],
    can_do: Callable[[str], bool],
    scarce: float = 0.5,
) -> Plan | None:
    """Plan for pain node ``pain``; None when no known goal that can be done serves it.

    ``availability`` maps resource node ids to f_c (missing: 1.0, i.e. plentiful); ``can_do``
    says whether a goal node is visible now.
    """
    goals: list[str] = []
    visited: set[str] = set()
    target = plan_target(graph, pain)
    while True:
        visited.add(target)
        best = _best_goal(graph, target, availability, can_do, visited)
        if best is None:
            break
        goals.append(best)
        visited.add(best)
        scarce_input = _scarce_input(graph, best, availability, scarce, visited)
        if scarce_input is None:
            break
        target = scarce_input
    return Plan(pain, tuple(goals)) if goals else None


#: A goal's inputs: what it uses up and what it needs but keeps; a plan provides both.
_INPUTS = ("consumes", "requires")


def _consumed(graph: nx.DiGraph, goal: str) -> list[str]:
    """The resources ``goal`` needs: consumed or required (kept), in edge order."""
    return [v for v, d in graph.succ[goal].items() if d.get("kind") in _INPUTS]


def _best_goal(
    graph: nx.DiGraph,
    target: str,
    availability: Mapping[str, float],
    can_do: Callable[[str], bool],
    visited: set[str],
) -> str | None:
    best: tuple[float, str] | None = None
    for goal, d in graph.pred[target].items():
        if d.get("kind") not in _SERVES or goal in visited or not can_do(goal):
            continue
        score = d.get("weight", 0.0)
        for c in _consumed(graph, goal):
            score *= availability.get(c, 1.0)
        # Ties go to the smaller node id, so the plan does not depend on insertion order.
        if best is None or score > best[0] or (score == best[0] and goal < best[1]):
            best = (score, goal)
    return None if best is None else best[1]


def _scarce_input(
    graph: nx.DiGraph,
    goal: str,
    availability: Mapping[str, float],
    scarce: float,
    visited: set[str],
) -> str | None:
    """The scarcest consumed resource of ``goal`` below ``scarce`` that some goal restores."""
    worst: tuple[float, str] | None = None
    for c in _consumed(graph, goal):
        f = availability.get(c, 1.0)
        if f >= scarce or c in visited:
            continue
        if not any(d.get("kind") == "restores" for d in graph.pred[c].values()):
            continue
        if worst is None or f < worst[0] or (f == worst[0] and c < worst[1]):
            worst = (f, c)
    return None if worst is None else worst[1]
