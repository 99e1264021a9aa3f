"""The motivated-learning agent: motivation picks a pain, deliberation plans, learning updates.

Each step: read the pains (primitive from the observation, abstract from the agent's own
formula) and let them compete (:mod:`.motivation`). The winner is served by backward planning
through the learned concept graph (:class:`~cogarch.deliberation.GoalIndex`); with no known
goal for it, the agent explores (:mod:`.explore`). With every pain below its threshold it is
curious; once curiosity is bored it keeps serving its strongest primitive pain, since idling
only lets pain grow. :mod:`.learning` then reads what the step changed. The agent sees only
:class:`~cogarch.world.Knowledge` and observations, never the rules.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import networkx as nx
import numpy as np

from cogarch.agents.ml.context import ContextProbes
from cogarch.agents.ml.explore import NOTHING, Explorer
from cogarch.agents.ml.learning import Learner, lacks_visible
from cogarch.agents.ml.memory import ConceptMemory
from cogarch.agents.ml.motivation import NO_WINNER, Motivation
from cogarch.agents.ml.params import MLParams
from cogarch.concepts import new_graph
from cogarch.concepts.graph import EDGE_KINDS
from cogarch.events import EventSink, Learned, PainReading, StepEvent
from cogarch.world import Knowledge, Observation, Visibility

_REASONS = ("planned", "exploring", "curious")
PLANNED, EXPLORING, CURIOUS = range(3)
NOT_PLANNED = -2  # no target (NO_WINNER is -1) has a plan kept for the current inputs
_NONE: tuple[tuple[int, float], ...] = ()


@dataclass(frozen=True)
class WarmStart:
    """What :meth:`MLAgent.warm_start` took from a graph: copied count and ignored ids."""

    matched: int
    ignored: tuple[str, ...]


class MLAgent:
    """Motivated learning on a concept graph built from experience (``concept_graph``)."""

    name = "ml"

    def __init__(self, params: MLParams | None = None) -> None:
        self.params = params or MLParams()
        self._memory: ConceptMemory | None = None
        self._empty = new_graph()

    # -- the Agent protocol -------------------------------------------------------------------

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        p = self.params
        self._k, self._emit = knowledge, emit
        self._memory = mem = ConceptMemory(knowledge)
        self._motivation = Motivation(
            thresholds=knowledge.pain_thresholds, memory=mem, params=p
        )
        self._learner = Learner(mem, self._motivation, p)
        context = p.explore == "context"
        self._explorer = Explorer(rng=rng, boredom_passes=p.boredom, keep_pass=context)
        self._rng, self._share = rng, p.curiosity_share
        self._probes = ContextProbes(mem) if context else None
        self._vis: Visibility | None = None
        self._can_do: Sequence[bool] = []
        self._res_visible: list[bool] = [False] * len(knowledge.resources)
        self._avail: tuple[float, ...] | list[float] = [1.0] * len(knowledge.resources)
        self._all_visible = False
        self._decided_for: Observation | None = None
        self._goals: list[int] = []
        self._winner, self._reason = NO_WINNER, CURIOUS
        #: What the plan weighed for the winner (goal, score), kept only when tracing.
        self._weighed: Sequence[tuple[int, float]] = _NONE
        # The inputs of the last decision (see act) and what it decided: the winner, and the
        # plan for the target planned last (NOT_PLANNED: none since the inputs changed).
        self._seen_pains: tuple[float, ...] | None = None
        self._seen_raw: tuple[float, ...] | None = None
        self._seen_rev = -1
        self._seen_winner = NO_WINNER
        self._planned_for = NOT_PLANNED
        self._goals_planned: list[int] = []
        #: The availability tuple _avail is the view of (None: recompute it).
        self._view_of: tuple[float, ...] | None = None
        #: The strongest abstract pain of _strongest_for at graph revision _strongest_rev.
        self._strongest: tuple[float, int] = (-1.0, -1)
        self._strongest_for: object = None
        self._strongest_rev = -1

    @property
    def concept_graph(self) -> nx.DiGraph:
        """The learned graph (schema: :mod:`cogarch.concepts.graph`); empty before reset."""
        return self._empty if self._memory is None else self._memory.graph

    @property
    def graph_revision(self) -> int:
        """Bumped whenever a node, edge, weight or bias of the graph changes."""
        return 0 if self._memory is None else self._memory.revision

    def act(self, observation: Observation) -> int:
        """This step's action: the winning pain (kept while the inputs repeat) served by
        :meth:`_serve`, or, with every pain below its threshold, curiosity."""
        vis = observation.visible
        if vis is not self._vis:
            self._on_stage(vis)
        self._decided_for = observation
        mot, mem = self._motivation, self._memory
        assert mem is not None  # set by reset, as the stage read above is: no _require call
        pains, raw = observation.pains, observation.availability
        # The winner and the plan read only the pains, f_c, the stage and the graph. The world
        # shares its tuples between the steps that did not change them and the memory bumps its
        # revision on every write, so when all four are the very same the last decision holds:
        # most steps of a large world (capped pains, nothing learned) decide nothing new.
        if pains is self._seen_pains and raw is self._seen_raw and mem.revision == self._seen_rev:
            avail, winner = self._avail, self._seen_winner
        else:
            if raw is not self._view_of:  # f_c changed (or the stage did): a new view
                self._avail = self._view(raw)
                self._view_of = raw if type(raw) is tuple else None
            avail = self._avail
            # The strongest abstract pain reads only f_c and the graph: kept while neither moves.
            if avail is not self._strongest_for or mem.revision != self._strongest_rev:
                self._strongest = mot.strongest_abstract(avail)
                self._strongest_for, self._strongest_rev = avail, mem.revision
            winner = self._seen_winner = mot.winner(pains, avail, self._strongest)
            self._planned_for = NOT_PLANNED
            if type(pains) is tuple and type(raw) is tuple:  # immutable: identity is content
                self._seen_pains, self._seen_raw, self._seen_rev = pains, raw, mem.revision
            else:
                self._seen_pains = None
        # Every pain below its threshold: curious, unless bored. ``curiosity_share`` (0 in the
        # paper) gives curiosity that share of the other decisions too; the draw is made only
        # when the share is set, so the paper's agent draws exactly what it always drew.
        curious = winner == NO_WINNER or (
            self._share > 0.0 and float(self._rng.random()) < self._share
        )
        if curious:
            action = None
            if self._probes is not None:
                action = self._probes.next(pains=pains, availability=avail, can_do=self._can_do)
            if action is None:
                action = self._explorer.curious(mem.facts)
            if action is not None:
                self._winner, self._goals, self._reason = NO_WINNER, [], CURIOUS
                return action
            if winner == NO_WINNER:
                winner = mot.strongest_primitive(pains)
        self._winner = winner
        return self._serve(winner, avail, mem)

    def _serve(self, winner: int, avail: Sequence[float], mem: ConceptMemory) -> int:
        """Serve ``winner``: the last goal of its plan, else explore for a goal relieving it."""
        if winner == self._planned_for:
            goals = self._goals_planned
        else:
            goals = mem.plan(
                winner, availability=avail, can_do=self._can_do, scarce=self.params.scarce
            )
            self._planned_for, self._goals_planned = winner, goals
        self._goals = goals
        if goals and self._probes is not None:
            missing = self._unrestorable_input(goals[-1], avail)
            if missing >= 0:  # explore: context, the plan ends at a scarce input (see below)
                self._reason = EXPLORING
                self._weighed = _NONE
                return self._explorer.explore(missing)
        if goals:
            self._reason = PLANNED
            self._weighed = _NONE
            if self._emit is not None:  # only a trace needs the alternatives: plan() is hot
                self._weighed = mem.candidates(winner, availability=avail, can_do=self._can_do)
            return goals[-1]
        self._reason = EXPLORING
        self._weighed = _NONE
        serving = mem.index.serves[winner]
        return self._explorer.explore(
            winner, {g for g, _ in serving} if serving else NOTHING
        )

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        if self._decided_for is not before:  # learning from a step it did not decide
            self._decided_for = None
            if before.visible is not self._vis:
                self._on_stage(before.visible)
            self._avail = self._view(before.availability)
            self._seen_pains = self._view_of = None  # _avail is not the last decision's view
            self._winner, self._goals, self._reason = NO_WINNER, [], CURIOUS
            self._weighed = _NONE
        if self._emit is None:
            # A step that changed nothing, by a goal with no known effect, teaches nothing.
            memory = self._learner.memory
            if after.relieved or after.changed or action in memory.edges:
                self._learner.update(before, action, after, visible=self._res_visible, log=None)
            elif lacks_visible(before):  # it may have lacked a kept input (learning.py)
                memory.last_failure[action] = before
            return
        log: list[Learned] = []
        self._learner.update(before, action, after, visible=self._res_visible, log=log)
        self._emit(self._event(before, log))

    # -- warm start ---------------------------------------------------------------------------

    def warm_start(self, graph: nx.DiGraph) -> WarmStart:
        """Copy the nodes and edges of ``graph`` whose names exist in this scenario (after reset).

        Abstract pains keep their bias and counts; goal edges keep weight, tries and successes.
        Everything naming a sensor, motor, pain or resource this scenario lacks is ignored.
        """
        mem = self._require()
        size = mem.graph.number_of_nodes() + mem.graph.number_of_edges()
        ignored: list[str] = []
        for node, data in graph.nodes(data=True):
            c = _abstract_resource(mem, node)
            if c is not None:
                if not mem.has_abstract(c):
                    mem.add_abstract(
                        c,
                        step=-1,
                        importance=int(_number(data.get("importance", 0)) or 0),
                        difficulty=int(_number(data.get("difficulty", 0)) or 0),
                        bias=max(0.0, _number(data.get("bias", 0.0)) or 0.0),
                    )
            elif mem.goal_action(node) is None and mem.target(node) is None:
                ignored.append(str(node))
        for u, v, data in graph.edges(data=True):
            kind = data.get("kind")
            name = f"{u} -{kind}-> {v}"
            if kind == "about":
                c = _abstract_resource(mem, u)
                if c is None or mem.resource_index(v) != c:
                    ignored.append(name)
                continue
            a, t = mem.goal_action(u), mem.target(v)
            weight = _number(data.get("weight", self.params.initial_weight))
            if a is None or t is None or kind not in EDGE_KINDS or weight is None or (
                (kind == "relieves") != (t < mem.n_pains)
            ):
                ignored.append(name)
                continue
            edge = mem.add_goal_edge(
                a, t, kind, weight=min(1.0, max(0.0, weight)), step=-1,
                tries=int(_number(data.get("tries", 0)) or 0),
                successes=int(_number(data.get("successes", 0)) or 0),
            )
            if edge is None:
                ignored.append(name)
        for node in graph.nodes:
            if mem.goal_action(node) is not None or mem.target(node) is not None:
                mem.add_known_node(node)
        mem.touch()
        matched = mem.graph.number_of_nodes() + mem.graph.number_of_edges() - size
        return WarmStart(matched=matched, ignored=tuple(ignored))

    # -- internals ----------------------------------------------------------------------------

    def _require(self) -> ConceptMemory:
        if self._memory is None:
            raise RuntimeError("MLAgent used before reset")
        return self._memory

    def _on_stage(self, vis: Visibility) -> None:
        old, self._vis = self._vis, vis
        # The view of f_c and what can be done change with the stage.
        self._seen_pains = self._view_of = None
        # The stage's read-only mask itself: the planner reads a few entries a step, and a list
        # of 10^6 bools built per stage cost more than all of them in a 10,000-step run.
        self._can_do = cast(Sequence[bool], vis.mask)  # indexed by action id, as a list is
        self._res_visible = [i in vis.resources for i in range(len(self._k.resources))]
        self._all_visible = all(self._res_visible)
        n = len(vis.mask)  # = vis.actions, as an array (every pair: no pass over the mask)
        actions = np.arange(n) if len(vis.actions) == n else np.flatnonzero(vis.mask)
        if self._probes is None:
            self._explorer.on_stage(actions)
            return
        # explore: context. The pairs of a sensor and a motor that appeared together go first
        # (a motor becomes visible with a sensor that has a rule using it); the probes learn
        # which resources this stage introduced.
        first: list[int] = []
        introduced = sorted(vis.resources)
        if old is not None:
            n_motors = len(self._k.motors)
            motors = sorted(vis.motors - old.motors)
            first = [s * n_motors + m for s in sorted(vis.sensors - old.sensors) for m in motors]
            introduced = sorted(vis.resources - old.resources)
        self._explorer.on_stage(actions, first=first)
        self._probes.on_stage(stage=vis, visible=sorted(vis.resources), introduced=introduced)

    def _unrestorable_input(self, goal: int, avail: Sequence[float]) -> int:
        """``explore: context``: the target of a scarce input of ``goal`` no known goal
        restores (its availability below ``scarce``, visible), or -1.

        The planner then has nothing better than ``goal``, which fails with probability
        ``1 - f_c``, and a capped pain that always wins keeps the agent trying it: without this
        rule a 50-level normal chain spends millions of steps there. The input being below
        full is the one context in which its restorer's effect can show, so the agent looks for
        that restorer now, in the input's own exploration pass.
        """
        mem = self._require()
        n, serves = mem.n_pains, mem.index.serves
        for c in mem.index.consumes[goal]:
            if avail[c] < self.params.scarce and self._res_visible[c] and not serves[n + c]:
                return n + c
        return -1

    def _view(self, availability: tuple[float, ...]) -> tuple[float, ...] | list[float]:
        """f_c as the agent plans with it: a resource not visible yet counts as plentiful."""
        if self._all_visible:
            return availability
        return [a if v else 1.0 for a, v in zip(availability, self._res_visible, strict=True)]

    def _event(self, before: Observation, learned: list[Learned]) -> StepEvent:
        """This step's event; the runner adds the step, action and outcome."""
        mem, mot = self._require(), self._motivation
        readings = [
            PainReading(mem.target_ids[i], float(v), True, mot.thresholds[i])
            for i, v in enumerate(before.pains)
        ]
        readings += [
            PainReading(mem.abstract_ids[c], mot.abstract_value(c, self._avail), False,
                        self.params.abstract_threshold)
            for c in mot.abstract
        ]
        winner = None if self._winner == NO_WINNER else self._winner_id(self._winner)
        plan: tuple[str, ...] = ()
        if winner is not None:
            plan = (winner, *(mem.goal_ids[g] for g in self._goals))
        # Alternatives only where there were some: a lone candidate adds nothing to the trace.
        weighed = self._weighed if winner is not None and len(self._weighed) > 1 else []
        return StepEvent(
            reason=_REASONS[self._reason],  # type: ignore[arg-type]
            pains=tuple(readings),
            winner=winner,
            plan=plan,
            learned=tuple(learned),
            alternatives=tuple((mem.goal_ids[g], float(score)) for g, score in weighed),
        )

    def _winner_id(self, winner: int) -> str:
        mem = self._require()
        if winner < mem.n_pains:
            return mem.target_ids[winner]
        return mem.abstract_ids[winner - mem.n_pains]


def _number(value: object) -> float | None:
    """A finite float from a graph attribute (files may hold strings), or None."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _abstract_resource(mem: ConceptMemory, node: object) -> int | None:
    if not isinstance(node, str) or not node.startswith("abstract:"):
        return None
    try:
        return mem.abstract_ids.index(node)
    except ValueError:
        return None
