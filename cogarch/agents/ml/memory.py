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

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TypeVar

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
from cogarch.world import Knowledge, Observation

T = TypeVar("T")


@dataclass(slots=True)
class KnownEdge:
    """One learned goal edge as the learner sees it: what it expects from the goal."""

    target: int  # pain index, or n_pains + resource index
    kind: EdgeKind  # relieves | restores | consumes | requires
    data: dict  # networkx's own edge-data dict (weight, tries, successes, created_at)


class ConceptMemory:
    """Names <-> indices, the networkx graph, and per-goal / per-target edge lists."""

    def __init__(self, knowledge: Knowledge) -> None:
        k = knowledge
        self.n_pains = len(k.pains)
        self.n_motors = len(k.motors)
        # Per-pair structures are built on demand: a 1,000-level chain has 10^6 pairs, and a
        # list of names, a list and a dict per pair took over 300 MB before the first step.
        self.goal_ids = GoalIds(k.sensors, k.motors)
        self.target_ids = [pain_id(p) for p in k.pains] + [resource_id(r) for r in k.resources]
        self.abstract_ids = [abstract_id(r) for r in k.resources]
        self.graph: nx.DiGraph = new_graph(scenario=k.scenario)
        self.revision = 0
        self.facts = 0  # edges and abstract pains learned: curiosity's measure of progress
        self.index = GoalIndex(
            n_pains=self.n_pains,
            goal_ranks=self.goal_ids.ranks(),
            resource_ranks=_ranks(self.target_ids[self.n_pains:]),
        )
        #: Per action id: the edges learned for that goal (empty: no known effect), and by target.
        self.edges: PerAction[list[KnownEdge]] = PerAction(())
        self.edge_to: PerAction[dict[int, KnownEdge]] = PerAction(_EMPTY)
        #: Per resource index: the abstract pain's node-attribute dict (None until created); its
        #: ``bias``, ``importance`` and ``difficulty`` are where those facts live.
        self.abstract_nodes: list[dict | None] = [None] * len(k.resources)
        #: Resource indices with an abstract pain, in the order they were created.
        self.abstract_order: list[int] = []
        #: Failed attempts to get a resource counted before its abstract pain exists; they move
        #: onto the node (its ``difficulty``) when it is created.
        self.early_difficulty: list[int] = [0] * len(k.resources)
        #: Per action id: the availabilities before its last try that did something (the
        #: observation's own tuple, shared, not copied); what it needs but keeps is read there.
        self.last_success: dict[int, tuple[float, ...]] = {}
        #: Per action id: the observation before its last try that changed nothing, kept only
        #: while a visible resource was at availability 0 (it may have lacked a kept input).
        #: Hidden resources read 0 too; keeping those tries would pin every stage's visibility
        #: of a large graded world (1 MB a stage at 1,000 levels).
        self.last_failure: dict[int, Observation] = {}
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
        self.edges.setdefault(action, []).append(known)
        self.edge_to.setdefault(action, {})[target] = known
        if kind in ("consumes", "requires"):  # both are inputs a plan must provide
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
        return self.goal_ids.action(node)

    def target(self, node: str) -> int | None:
        return self._target_of.get(node)

    def resource_index(self, node: str) -> int | None:
        t = self._target_of.get(node)
        return None if t is None or t < self.n_pains else t - self.n_pains


def _ranks(ids: Sequence[str]) -> list[int]:
    order = sorted(range(len(ids)), key=ids.__getitem__)
    ranks = [0] * len(ids)
    for position, i in enumerate(order):
        ranks[i] = position
    return ranks


_EMPTY: dict = {}


class PerAction(dict[int, T]):
    """action id -> value, for the few actions that have one; any other reads as ``empty``.

    ``empty`` is shared and must not be changed: writers use :meth:`setdefault`.
    """

    __slots__ = ("empty",)

    def __init__(self, empty: object) -> None:
        super().__init__()
        self.empty = empty

    def __missing__(self, action: int) -> T:
        return self.empty  # type: ignore[return-value]


class GoalIds(Sequence[str]):
    """The goal node id of every action id, computed when asked (``goal:Motor@Sensor``)."""

    def __init__(self, sensors: Sequence[str], motors: Sequence[str]) -> None:
        self.sensors, self.motors = tuple(sensors), tuple(motors)
        self._n = len(self.sensors) * len(self.motors)
        self._sensor = {s: i for i, s in enumerate(self.sensors)}
        self._motor = {m: i for i, m in enumerate(self.motors)}

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, action: int) -> str:  # type: ignore[override]
        if action < 0:
            action += self._n
        if not 0 <= action < self._n:
            raise IndexError(action)
        s, m = divmod(action, len(self.motors))
        return goal_id(self.motors[m], self.sensors[s])

    def __iter__(self) -> Iterator[str]:
        return (goal_id(m, s) for s in self.sensors for m in self.motors)

    def action(self, node: str) -> int | None:
        """The action id of goal node ``node``; None if it names no goal of this world."""
        if not node.startswith("goal:"):
            return None
        motor, at, sensor = node[5:].partition("@")
        m, s = self._motor.get(motor), self._sensor.get(sensor)
        if not at or m is None or s is None or goal_id(motor, sensor) != node:
            return None
        return s * len(self.motors) + m

    def ranks(self) -> GoalRanks:
        """Each action's position among the goal ids sorted as strings (see :class:`GoalRanks`)."""
        return GoalRanks(self.sensors, self.motors)


class GoalRanks(Sequence[int]):
    """Sorted-id position order of the goal ids, in O(sensors + motors) memory.

    ``goal:M@S`` strings compare by motor first: names are letters, digits, ``_`` and ``-``, never
    ``@``, so two motor names that differ decide at a character inside both or where the shorter
    one's ``@`` meets a character of the other; equal motors compare by sensor. So ranking the
    motors by ``M@`` and the sensors by name, rank = motor rank x sensors + sensor rank orders
    actions exactly as sorting their id strings does (the planner only compares ranks).
    """

    def __init__(self, sensors: Sequence[str], motors: Sequence[str]) -> None:
        self._ns, self._nm = len(sensors), len(motors)
        self._srank = _ranks(list(sensors))
        self._mrank = _ranks([f"{m}@" for m in motors])

    def __len__(self) -> int:
        return self._ns * self._nm

    def __getitem__(self, action: int) -> int:  # type: ignore[override]
        if action < 0:
            action += len(self)
        s, m = divmod(action, self._nm)
        return self._mrank[m] * self._ns + self._srank[s]
