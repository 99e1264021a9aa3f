"""Typed events: what an agent decided and learned in one step.

Agents never print. When given a sink at reset they may emit one :class:`StepEvent` per step, at
the end of ``learn``; the runner completes its envelope (step, agent, action, outcome). The trace
renderer, the JSON-lines trace file and the tests consume them. Fields that do not apply to an
agent stay at their defaults (the ML agent has no Q values, TD-FALCON has no plan).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Literal

from pydantic import ConfigDict

from cogarch.text import escape_controls

if TYPE_CHECKING:
    from cogarch.world import Knowledge, Observation

#: How trace files are read back (pydantic validates these dataclasses directly): exact types,
#: finite numbers, no unknown fields.
_READ_STRICTLY = ConfigDict(strict=True, allow_inf_nan=False, extra="forbid")

#: Why the action was chosen. ML: planned / exploring / curious. TD-FALCON and Q: exploit /
#: explore. Baselines: random / oracle. ``unstated``: the agent emitted no event that step.
Reason = Literal[
    "planned", "exploring", "curious", "exploit", "explore", "random", "oracle", "unstated"
]

#: What was learned: a new node, a new edge, a new abstract pain, a changed weight, a new or
#: updated TD-FALCON category, a changed bias.
LearnedKind = Literal["node", "edge", "abstract_pain", "weight", "bias", "category"]


@dataclass(frozen=True, slots=True)
class PainReading:
    """One pain as the agent sees it this step, with the threshold it must reach to win."""

    __pydantic_config__ = _READ_STRICTLY

    name: str  # node id, e.g. "pain:hunger" or "abstract:food"
    value: float
    primitive: bool
    threshold: float | None = None  # None: not reported (older trace files)


@dataclass(frozen=True, slots=True)
class Learned:
    """One thing learned this step, e.g. a new edge ``goal:Eat@Food -relieves-> pain:hunger``."""

    __pydantic_config__ = _READ_STRICTLY

    kind: LearnedKind
    subject: str  # node id, or "u -kind-> v" for an edge
    detail: str = ""
    value: float | None = None  # new weight, bias, or category index


@dataclass(frozen=True, slots=True)
class StepEvent:
    """One step of one agent: decision, outcome and learning.

    The runner fills the envelope (``step``, ``agent``, ``action``, ``outcome``); an agent sets
    only what it alone knows, and need not emit at all.
    """

    __pydantic_config__ = _READ_STRICTLY

    step: int = 0  # index of the step (0-based)
    agent: str = ""
    action: str = ""  # "Motor@Sensor"
    reason: Reason = "unstated"
    pains: tuple[PainReading, ...] = ()
    winner: str | None = None  # winning pain node id; None when curious
    plan: tuple[str, ...] = ()  # winner first, then goals down to the action, e.g.
    # ("pain:hunger", "goal:Eat@Food", "goal:Buy@Grocery")
    outcome: str = ""  # what the action changed, e.g. "hunger -0.42, food -0.22"
    learned: tuple[Learned, ...] = ()
    q_values: tuple[tuple[str, float], ...] = ()  # top candidates (TD-FALCON, Q)
    td_error: float | None = None
    categories: int | None = None  # TD-FALCON category count after the step
    extra: dict[str, Any] = field(default_factory=dict)
    #: The candidates the choice weighed, best (the one taken) first, with their scores; ML:
    #: the goals that could serve the winner, scored weight x availability of what each
    #: consumes. Set only when there was more than one.
    alternatives: tuple[tuple[str, float], ...] = ()
    #: The agent's own sentence for the trace's ``why`` line (a plug-in's way to explain its
    #: choice); empty: the trace explains ``reason`` itself.
    why: str = ""
    #: Primitive steps the action took beyond its first (a Crafter macro's); 0 for one step,
    #: and then left out of the trace file, so one-step worlds' traces read as before.
    extra_steps: int = 0

    def to_dict(self) -> dict[str, Any]:
        """The event as plain data; ``alternatives`` and ``why`` only when set, so the trace
        files of agents that give neither read as before they existed."""
        data = asdict(self)
        for key in OPTIONAL:
            if not data[key]:
                del data[key]
        return data


EventSink = Callable[[StepEvent], None]
#: Longest ``why`` an event stores and the trace's why line shows (docs/agents.md).
MAX_WHY = 300


def stored_why(text: str) -> str:
    """An agent's own sentence as a trace stores it: one line (runs of white space as one
    space), control characters as visible escapes, at most :data:`MAX_WHY` characters (a
    longer one cut, ending in ``…``), so a plug-in's 100,000-character ``why`` is not written
    at every step (issue 32, A9) and no reader refuses what was written."""
    line = escape_controls(" ".join(text.split()))
    return line if len(line) <= MAX_WHY else line[: MAX_WHY - 1] + "…"

#: Fields every stored event has (the runner fills them; agents need not).
ENVELOPE = ("step", "agent", "action", "reason")
#: Fields a stored event holds only when the agent set them.
OPTIONAL = ("alternatives", "why", "extra_steps")


def describe_outcome(knowledge: Knowledge, after: Observation) -> str:
    """A short text of what the last action changed, e.g. ``hunger -0.42, food -0.22``."""
    parts = [f"{knowledge.pains[i]} -{d:.2f}" for i, d in after.relieved]
    parts += [f"{knowledge.resources[i]} {d:+.2f}" for i, d in after.changed]
    return ", ".join(parts) if parts else "nothing"
