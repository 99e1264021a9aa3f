"""The agent interface every learner implements, and the typed parameter base.

An agent is reset with what it may know (:class:`~cogarch.world.Knowledge`), a generator and
an optional event sink; it then picks an action for each observation and learns from each
transition. Agents that keep a concept graph expose it as ``concept_graph`` and bump
``graph_revision`` whenever it changes, so evaluation need not re-read an unchanged graph.
"""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Mapping
from typing import Annotated, Any, ClassVar, Protocol, runtime_checkable

import networkx as nx
import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator
from pydantic_core import PydanticCustomError

from cogarch.events import EventSink
from cogarch.world import Knowledge, Observation


#: Largest magnitude of any integer parameter: far above every meaningful value, and small
#: enough that arithmetic, allocation checks and error messages stay cheap.
MAX_INT = 2**53
#: Largest magnitude of any float parameter. Every parameter means something far below it (a
#: rate, a weight, a Q value of at most 1 / (1 - discount) for rewards in [0, 1]), and it keeps
#: every quantity a parameter reaches finite: sums of a few parameters times values in [0, 1]
#: (falcon's choice function, a TD error of q or dyna) stay below 1e7, where 1e308 overflowed
#: to infinity and NaN (issue 25, F2). The same bound as a scenario's pain rates.
MAX_FLOAT = 1e6


class AgentParams(BaseModel):
    """Base of every agent's parameters: strict, finite, bounded; unknown keys are errors.

    Strict: a quoted ``"3"`` is not a number and ``"no"`` is not a boolean (an integer is fine
    where a float is expected). Floats must be finite (no NaN or infinity) and within
    +-:data:`MAX_FLOAT`, integers within +-:data:`MAX_INT`. Subclasses inherit all of this, so
    every field added later is checked the same way, by ``run``, ``sweep`` and ``compare``
    alike (they all call :func:`cogarch.agents.agent_params`).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)

    #: Named parameter sets, chosen by a ``preset`` field (``NAME@PRESET`` on the command
    #: line): each maps fields to the values the preset gives them. A preset fills only the
    #: fields the input leaves out, so a field set explicitly overrides it.
    PRESETS: ClassVar[Mapping[str, Mapping[str, Any]]] = {}

    @model_validator(mode="before")
    @classmethod
    def _fill_preset(cls, data: Any) -> Any:
        """The input with its preset's values (or the default preset's) where it gives none.

        An unknown preset name is left for the ``preset`` field's own validation to report.
        """
        if not cls.PRESETS or not isinstance(data, Mapping) or "preset" not in cls.model_fields:
            return data
        name = data.get("preset", cls.model_fields["preset"].default)
        if isinstance(name, str) and name in cls.PRESETS:
            return {**cls.PRESETS[name], **data}
        return data

    @field_validator("*", mode="after")
    @classmethod
    def _bounded_numbers(cls, value: Any) -> Any:
        """Every integer (also inside tuples) within +-MAX_INT, every float within +-MAX_FLOAT."""
        items = value if isinstance(value, tuple) else (value,)
        for v in items:
            if isinstance(v, int) and not isinstance(v, bool) and abs(v) > MAX_INT:
                raise ValueError(f"integer too large (at most {MAX_INT} in magnitude)")
            if isinstance(v, float) and abs(v) > MAX_FLOAT:
                raise PydanticCustomError(
                    "too_large",
                    f"must be at most {MAX_FLOAT:,.0f} in magnitude (larger values overflow to "
                    "infinity in the agent's arithmetic)",
                )
        return value


def _list_to_tuple(value: Any) -> Any:
    """YAML and JSON give lists; fixed-length parameters are tuples in Python."""
    return tuple(value) if isinstance(value, list) else value


def triple(*, ge: float | None = None, gt: float | None = None, le: float | None = None) -> Any:
    """A (S, A, R) triple of finite floats, each within the given bounds; lists accepted."""
    item = Annotated[float, Field(ge=ge, gt=gt, le=le)]
    return Annotated[tuple[item, item, item], BeforeValidator(_list_to_tuple)]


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


@runtime_checkable
class WarmStartable(GraphAgent, Protocol):
    """A graph agent that can start from a concept graph exported earlier (after ``reset``).

    ``warm_start`` returns what it copied: an object with ``matched`` (nodes and edges copied)
    and ``ignored`` (ids naming nothing in this scenario).
    """

    def warm_start(self, graph: nx.DiGraph) -> Any: ...


#: Why an agent that declares ``checkpoints = False`` without a reason cannot be checkpointed.
NO_CHECKPOINT_REASON = "it does not support checkpoints"


@dataclass(frozen=True)
class Capabilities:
    """What an agent can do beyond the :class:`Agent` protocol, declared on its class.

    An agent declares them as class attributes (``privileged = True``, ``checkpoints = False``
    with ``checkpoint_refusal = "why"``) or by implementing a protocol (:class:`GraphAgent`,
    :class:`WarmStartable`); undeclared means the default below. :func:`capabilities` is the
    one place they are read, so a plug-in agent declares them the same way.
    """

    #: Reads the rule table (the oracle, the exact floor's policy): never sealed from it.
    privileged: bool = False
    #: Its state can be pickled into a checkpoint and continued exactly.
    checkpoints: bool = True
    checkpoint_refusal: str = NO_CHECKPOINT_REASON
    #: Keeps a concept graph (``concept_graph``, ``graph_revision``).
    concept_graph: bool = False
    #: Can start from an exported concept graph (``warm_start``).
    warm_start: bool = False

    def graph_of(self, agent: object) -> nx.DiGraph | None:
        """``agent``'s concept graph, or None for an agent that keeps none."""
        return agent.concept_graph if self.concept_graph else None  # type: ignore[attr-defined]


def capabilities(agent: object) -> Capabilities:
    """The capabilities an agent (a class or an instance) declares; a wrapper's ``unwrap()``
    names the agent whose capabilities are meant."""
    if not isinstance(agent, type) and callable(getattr(type(agent), "unwrap", None)):
        agent = agent.unwrap()  # type: ignore[attr-defined]  # a wrapper (a guarded plug-in)
    cls = agent if isinstance(agent, type) else type(agent)
    has_graph = hasattr(cls, "concept_graph") or hasattr(agent, "concept_graph")
    return Capabilities(
        privileged=bool(getattr(cls, "privileged", False)),
        checkpoints=bool(getattr(cls, "checkpoints", True)),
        checkpoint_refusal=str(getattr(cls, "checkpoint_refusal", NO_CHECKPOINT_REASON)),
        concept_graph=has_graph,
        warm_start=has_graph and callable(getattr(cls, "warm_start", None)),
    )
