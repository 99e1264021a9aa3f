"""The oracle: perfect knowledge of the rules, the same backward planner as the ML agent.

It plans on the true dependency graph (:func:`cogarch.concepts.evaluation.truth_graph`) for
the largest primitive pain, restoring any consumed resource whose availability is below
``scarce``. It is a strong hand-written policy, not a proven optimum and so not a floor: the
exact optimum of small worlds is :func:`cogarch.paper.optimum.exact_floor`, and the
reproduction's floor on larger ones is this oracle with ``scarce`` chosen by search
(:mod:`cogarch.paper.floors`).
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from cogarch.agents import search
from cogarch.agents.base import AgentParams
from cogarch.concepts import goal_id, pain_id, resource_id
from cogarch.deliberation import plan_backward
from cogarch.concepts.evaluation import truth_graph
from cogarch.events import EventSink, StepEvent
from cogarch.world import Knowledge, Observation, RuleTable


class OracleParams(AgentParams):
    scarce: float = Field(
        default=0.5, gt=0.0, le=1.0, description="Restore a resource whose f_c is below this."
    )

    #: What ``cogarch tune oracle`` searches: the grid the reproduction's floors search
    #: (0.3 to 0.9 in steps of 0.1).
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.FloatRange(
            "scarce", 0.3, 0.9, step=0.1,
            why="The floors' grid: below 0.3 a resource is nearly gone before the plan turns "
            "to it, above 0.9 the plan restores resources that are nearly full.",
        ),
    )


class OracleAgent:
    name = "oracle"
    privileged = True  # it reads the rule table, by design

    def __init__(self, params: OracleParams | None = None, *, rules: RuleTable) -> None:
        self.params = params or OracleParams()
        self.rules = rules
        self._graph = truth_graph(rules)
        self._goal_action = {
            goal_id(rules.motors[r.motor], rules.sensors[r.sensor]): r.action for r in rules.rules
        }
        self._pain_nodes = [pain_id(p) for p in rules.pains]
        self._res_nodes = [resource_id(r) for r in rules.resources]
        self._plan: tuple[str, ...] = ()

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None:
        self._k, self._rng, self._emit = knowledge, rng, emit

    def act(self, observation: Observation) -> int:
        vis = observation.visible
        availability = {
            node: (observation.availability[i] if i in vis.resources else 1.0)
            for i, node in enumerate(self._res_nodes)
        }
        mask = vis.mask
        order = sorted(range(len(self._pain_nodes)), key=lambda i: -observation.pains[i])
        for i in order:
            plan = plan_backward(
                self._graph,
                self._pain_nodes[i],
                availability=availability,
                can_do=lambda g: bool(mask[self._goal_action[g]]),
                scarce=self.params.scarce,
            )
            if plan is not None:
                self._plan = plan.chain
                return self._goal_action[plan.action]
        self._plan = ()
        return vis.actions[int(self._rng.integers(len(vis.actions)))]

    def learn(self, before: Observation, action: int, after: Observation) -> None:
        if self._emit is not None:
            self._emit(
                StepEvent(
                    reason="oracle",
                    winner=self._plan[0] if self._plan else None,
                    plan=self._plan,
                )
            )
