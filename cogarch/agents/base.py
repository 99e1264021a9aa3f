"""The agent interface every learner implements, and the typed parameter base.

An agent is reset with what it may know (:class:`~cogarch.world.Knowledge`), a generator and
an optional event sink; it then picks an action for each observation and learns from each
transition. Agents that keep a concept graph expose it as ``concept_graph`` and bump
``graph_revision`` whenever it changes, so evaluation need not re-read an unchanged graph.
"""

from __future__ import annotations

from typing import Annotated, Any, Protocol, runtime_checkable

import networkx as nx
import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator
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
