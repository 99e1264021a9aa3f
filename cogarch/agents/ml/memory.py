"""The agent's concept graph (networkx, the graph of record) and the fast indices beside it.

Every learned fact lives in the graph, in the schema of :mod:`cogarch.concepts.graph`, and
:class:`ConceptMemory` is the graph's only writer: learning and warm start go through its methods
(:meth:`~ConceptMemory.add_goal_edge`, :meth:`~ConceptMemory.strengthen`,
:meth:`~ConceptMemory.weaken`, :meth:`~ConceptMemory.add_abstract`,
:meth:`~ConceptMemory.set_abstract`, :meth:`~ConceptMemory.add_known_node`), each of which bumps
``revision``. For the per-step hot path the memory also keeps int-indexed lists that hold *the
same* edge-data dicts networkx stores, so nothing is rebuilt per step. Targets are ints: primitive
pain ``i`` is ``i``, resource ``c`` is ``n_pains + c``. Deliberation is reached only through
:meth:`~ConceptMemory.plan` and :meth:`~ConceptMemory.serves`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx

from cogarch.concepts import (
    abstract_id,
    add_edge,
    add_node,
    goal_id,
    new_graph,
    pain_id,
    resource_id,
)
from cogarch.concepts.graph import EdgeKind
from cogarch.deliberation import GoalIndex
from cogarch.world import Knowledge


@dataclass(slots=True)
class KnownEdge:
    """One learned goal edge as the learner sees it: what it expects from the goal."""

    target: int  # pain index, or n_pains + resource index
    kind: EdgeKind  # relieves | restores | consumes
    data: dict  # networkx's own edge-data dict (weight, tries, successes, created_at)


class ConceptMemory:
    """Names <-> indices, the networkx graph, and per-goal / per-target edge lists."""

    def __init__(self, knowledge: Knowledge) -> None:
        k = knowledge
        self.n_pains = len(k.pains)
        self.n_motors = len(k.motors)
        self.goal_ids = [goal_id(m, s) for s in k.sensors for m in k.motors]
        self.target_ids = [pain_id(p) for p in k.pains] + [resource_id(r) for r in k.resources]
        self.abstract_ids = [abstract_id(r) for r in k.resources]
        self.graph: nx.DiGraph = new_graph(scenario=k.scenario)
        self.revision = 0
        self.facts = 0  # edges and abstract pains learned: curiosity's measure of progress
        self.index = GoalIndex(
            n_pains=self.n_pains,
            goal_ranks=_ranks(self.goal_ids),
            resource_ranks=_ranks(self.target_ids[self.n_pains:]),
        )
        #: Per action id: the edges learned for that goal (empty: no known effect), and by target.
        self.edges: list[list[KnownEdge]] = [[] for _ in self.goal_ids]
        self.edge_to: list[dict[int, KnownEdge]] = [{} for _ in self.goal_ids]
        #: Per resource index: the abstract pain's node-attribute dict (None until created); its
        #: ``bias``, ``importance`` and ``difficulty`` are where those facts live.
        self.abstract_nodes: list[dict | None] = [None] * len(k.resources)
        #: Resource indices with an abstract pain, in the order they were created.
        self.abstract_order: list[int] = []
        #: Failed attempts to get a resource counted before its abstract pain exists; they move
        #: onto the node (its ``difficulty``) when it is created.
        self.early_difficulty: list[int] = [0] * len(k.resources)
        self._goal_of = {g: a for a, g in enumerate(self.goal_ids)}
        self._target_of = {t: i for i, t in enumerate(self.target_ids)}
        for p in self.target_ids[: self.n_pains]:
            add_node(self.graph, p, created_at=0)

    def edge(self, action: int, target: int) -> KnownEdge | None:
        return self.edge_to[action].get(target)

    def add_goal_edge(
        self, action: int, target: int, kind: EdgeKind, *, weight: float, step: int,
        tries: int = 1, successes: int = 1,
    ) -> KnownEdge | None:
        """Learn ``goal -kind-> target``; None if the goal already has another edge to it."""
        g, t = self.goal_ids[action], self.target_ids[target]
        if self.graph.has_edge(g, t):
            return None
        add_node(self.graph, g, created_at=step)
        add_node(self.graph, t, created_at=step)
        add_edge(self.graph, g, t, kind, weight=weight, created_at=step)
        data = self.graph.adj[g][t]
        data["tries"], data["successes"] = tries, successes
        known = KnownEdge(target, kind, data)
        self.edges[action].append(known)
        self.edge_to[action][target] = known
        if kind == "consumes":
            self.index.add_consumes(action, target - self.n_pains)
        else:
            self.index.add_serves(action, target, data)
        self.revision += 1
        self.facts += 1
        return known

    def add_abstract(self, resource: int, *, step: int, **attrs: object) -> dict:
        """Create the abstract pain for lack of ``resource`` and its ``about`` edge."""
        a, r = self.abstract_ids[resource], self.target_ids[self.n_pains + resource]
        add_node(self.graph, a, created_at=step, **attrs)
        add_edge(self.graph, a, r, "about", weight=1.0, created_at=step)
        self.revision += 1
        self.facts += 1
        node = self.abstract_nodes[resource] = self.graph.nodes[a]
        self.abstract_order.append(resource)
        self.early_difficulty[resource] = 0
        return node

    def has_abstract(self, resource: int) -> bool:
        return self.abstract_nodes[resource] is not None

    def abstract_counts(self, resource: int) -> tuple[int, int]:
        """(importance, difficulty) of ``resource``: from its abstract pain's node, or (0, the
        failures counted so far) before it exists."""
        node = self.abstract_nodes[resource]
        if node is None:
            return 0, self.early_difficulty[resource]
        return int(node["importance"]), int(node["difficulty"])

    def count_early_failure(self, resource: int) -> None:
        """A failed attempt to get ``resource`` before its abstract pain exists."""
        self.early_difficulty[resource] += 1

    def strengthen(self, edge: KnownEdge, eta: float) -> float:
        """An observed, expected effect: one more try and success, ``w += eta (1 - w)``."""
        d = edge.data
        d["tries"] += 1
        d["successes"] += 1
        d["weight"] += eta * (1.0 - d["weight"])
        self.revision += 1
        return float(d["weight"])

    def weaken(self, edge: KnownEdge, eta_failure: float, min_weight: float) -> float:
        """An expected effect that did not happen: one more try, ``w -= eta_failure w``."""
        d = edge.data
        d["tries"] += 1
        d["weight"] = max(min_weight, d["weight"] - eta_failure * d["weight"])
        self.revision += 1
        return float(d["weight"])

    def set_abstract(
        self, resource: int, *, bias: float, importance: int, difficulty: int
    ) -> bool:
        """Store the abstract pain's bias and counts on its node; True if the bias changed."""
        node = self.abstract_nodes[resource]
        assert node is not None, "set_abstract before add_abstract"
        changed = bool(node["bias"] != bias)
        node["bias"] = bias
        node["importance"] = importance
        node["difficulty"] = difficulty
        self.revision += 1
        return changed

    def add_known_node(self, node: str) -> bool:
        """Add a node this scenario names (warm start); True if it is new."""
        if node in self.graph:
            return False
        add_node(self.graph, node, created_at=-1)
        return True

    def touch(self) -> None:
        """Mark the graph changed (after a batch of writes, e.g. a warm start)."""
        self.revision += 1

    # -- deliberation, through a narrow interface ------------------------------------------------

    def plan(
        self, winner: int, *, availability: Sequence[float], can_do: Sequence[bool], scarce: float
    ) -> list[int]:
        """Goals (action ids) that serve target ``winner``, from the winner down to the action."""
        return self.index.plan(winner, availability=availability, can_do=can_do, scarce=scarce)

    def candidates(
        self, target: int, *, availability: Sequence[float], can_do: Sequence[bool]
    ) -> list[tuple[int, float]]:
        """The goals that could serve ``target`` now and their scores, best first."""
        return self.index.candidates(target, availability=availability, can_do=can_do)

    def serves(self, target: int, action: int) -> bool:
        """True if the goal of ``action`` is known to relieve or restore ``target``."""
        return any(g == action for g, _ in self.index.serves[target])

    # -- names ------------------------------------------------------------------------------------

    def goal_action(self, node: str) -> int | None:
        return self._goal_of.get(node)

    def target(self, node: str) -> int | None:
        return self._target_of.get(node)

    def resource_index(self, node: str) -> int | None:
        t = self._target_of.get(node)
        return None if t is None or t < self.n_pains else t - self.n_pains


def _ranks(ids: list[str]) -> list[int]:
    order = sorted(range(len(ids)), key=ids.__getitem__)
    ranks = [0] * len(ids)
    for position, i in enumerate(order):
        ranks[i] = position
    return ranks
