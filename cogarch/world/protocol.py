"""The contract every world meets: what the runner, the agents, the trace, the checkpoints and
the Gymnasium environment may ask of a world, whoever simulates it.

A world is stepped one action id at a time (``sensor * |M| + motor``, a ``Motor@Sensor`` goal)
and answers with an :class:`~cogarch.world.core.Observation`: the visible pairs, the primitive
pains, each resource's availability and what the last action changed. Agents are told only the
world's :class:`~cogarch.world.core.Knowledge` (names and sizes); the rule table
(:attr:`WorldProtocol.rules`) is the truth that only the oracle, the learned-all tracker and
``graph check`` read, sealed while a learner runs.

Two worlds meet it: the YAML resource world (:class:`cogarch.world.core.World`) and the Crafter
adapter (:mod:`cogarch.world.crafter`). A world may add its own metrics to a run's record
(:meth:`WorldProtocol.summary`); the YAML world adds none, so its records are what they were.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from cogarch.scenario.model import Mode
from cogarch.world.core import Knowledge, Observation
from cogarch.world.rules import RuleTable


@runtime_checkable
class WorldProtocol(Protocol):
    """One simulated world: ``reset`` with a generator, then ``step`` with action ids.

    Same scenario, mode and generator seed: the same observations, bit for bit.
    """

    #: ``normal`` or ``graded``: whether the visible pairs grow over the run.
    mode: Mode

    @property
    def rules(self) -> RuleTable:
        """The true rule table: the oracle's plan and the truth a learned graph is checked
        against (sealed while a non-privileged agent runs)."""
        ...

    def knowledge(self) -> Knowledge:
        """What an agent may be told before it acts: names, sizes, thresholds, never rules."""
        ...

    def reset(self, *, rng: np.random.Generator, steps: int | None = None) -> Observation:
        """Start a run from ``rng``; the observation at step 0. ``steps`` is the run's budget
        of primitive steps (None: unbounded): an action that takes several never passes it."""
        ...

    def step(self, action: int) -> Observation:
        """Do one action id; the observation after it. Its ``step`` counts the world's
        primitive steps, which the run's budget and every metric count; an action that took
        several lists P_p after each in ``path``."""
        ...

    def summary(self) -> dict[str, Any] | None:
        """The world's own metrics of the run so far for the record (under ``world``), or None
        when it has none beyond cogarch's pain metrics."""
        ...
