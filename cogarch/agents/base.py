"""The agent interface every learner implements, and the typed parameter base.

An agent is reset with what it may know (:class:`~cogarch.world.Knowledge`), a generator and
an optional event sink; it then picks an action for each observation and learns from each
transition. Agents that keep a concept graph expose it as ``concept_graph`` and bump
``graph_revision`` whenever it changes, so evaluation need not re-read an unchanged graph.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import networkx as nx
import numpy as np
from pydantic import BaseModel, ConfigDict

from cogarch.events import EventSink
from cogarch.world import Knowledge, Observation


class AgentParams(BaseModel):
    """Base of every agent's parameters: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoParams(AgentParams):
    """For agents without parameters."""


@runtime_checkable
class Agent(Protocol):
    """What the runner drives. Keyword-only ``reset``; ``act`` returns a visible action id."""

    name: str

    def reset(
        self, *, knowledge: Knowledge, rng: np.random.Generator, emit: EventSink | None = None
    ) -> None: ...

    def act(self, observation: Observation) -> int: ...

    def learn(self, before: Observation, action: int, after: Observation) -> None: ...


@runtime_checkable
class GraphAgent(Agent, Protocol):
    """An agent with a concept graph (schema: :mod:`cogarch.concepts.graph`)."""

    concept_graph: nx.DiGraph
    graph_revision: int
