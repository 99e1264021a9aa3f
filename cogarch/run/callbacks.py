"""Callbacks of the run loop: what observes a run, and what may stop it.

:func:`cogarch.run.loop.run_spec` is the one loop every command, sweep, tuner and the surface
share. Whatever else happens during a run (a progress bar, the contract checker, checkpoint
saves, stopping once everything is learned, a tuner's intermediate values) is a
:class:`Callback`: it sees the run through a :class:`RunState` and stops it by returning
``False`` from :meth:`Callback.on_step` (as in Stable-Baselines3), or aborts it by raising.

A run stopped by a callback is still scored, over the steps it ran; its record says
``steps_run`` and ``stopped_by`` (:func:`cogarch.run.record.score`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar

if TYPE_CHECKING:  # types only: callbacks sit below the agents and the runner
    from cogarch.agents.base import Agent
    from cogarch.concepts.evaluation import LearnedAllTracker
    from cogarch.run.pain import PainSummary
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.model import Scenario
    from cogarch.world import Observation, WorldProtocol


@dataclass
class RunState:
    """A run as its callbacks see it; the loop updates it in place after every step.

    ``t`` is the number of steps done, ``pain`` the run's pain summary so far
    (:mod:`cogarch.run.pain`; :meth:`mean_pain` its mean), ``obs`` the current observation
    (after step ``t - 1``) and ``action`` the last action taken (None before the first step).
    """

    spec: RunSpec
    scenario: Scenario
    world: WorldProtocol
    agent: Agent
    tracker: LearnedAllTracker | None
    pain: PainSummary
    obs: Observation
    t: int = 0
    action: int | None = None
    #: Objects rebuilt from the spec, saved by name only when the state is pickled.
    shared: Mapping[str, object] = field(default_factory=dict)
    started: float = field(default_factory=time.perf_counter)
    elapsed_before: float = 0.0

    @property
    def steps(self) -> int:
        """The run's planned length."""
        return self.spec.steps

    @property
    def learned_all_at(self) -> int | None:
        return None if self.tracker is None else self.tracker.learned_all_at

    def mean_pain(self) -> float:
        """Mean pain of the ``t`` steps done (as ``mean_pain`` of a run stopped now)."""
        return self.pain.mean_through(self.t)

    def elapsed(self) -> float:
        """Seconds of agent loop so far, including those before a resume."""
        return self.elapsed_before + time.perf_counter() - self.started


class Callback:
    """One observer of the run loop; every hook does nothing unless overridden.

    Hooks, in the order the loop calls them: :meth:`on_start` once (after the agent's reset,
    or after a resume), then per step :meth:`on_act` (the action chosen, before the world
    steps), :meth:`on_stage` (when the step revealed a new stage) and :meth:`on_step` (after
    the agent learned), and :meth:`on_end` once when the run stops, for whatever reason it
    stops normally.
    """

    #: Says why the run stopped when this callback stopped it (the record's ``stopped_by``).
    name = "callback"
    #: Whether :meth:`on_step` may stop the run. A run that may stop early keeps the part of
    #: its pain its tail window may need (:mod:`cogarch.run.pain`); one whose callbacks all
    #: say False keeps none. A callback that says False and stops the run is an error.
    stops: ClassVar[bool] = True

    def on_start(self, run: RunState) -> None:
        """The run is about to take step ``run.t`` (0, or the step it resumes from)."""

    def on_act(self, run: RunState, action: object) -> None:
        """The agent chose ``action`` at step ``run.t``; raise to refuse it."""

    def on_stage(self, run: RunState) -> None:
        """Step ``run.t - 1`` revealed stage ``run.obs.visible.stage``."""

    def on_step(self, run: RunState) -> bool | None:
        """Step ``run.t - 1`` is done and learned from; return ``False`` to stop the run."""
        return None

    def on_end(self, run: RunState) -> None:
        """The run stopped after ``run.t`` steps (its planned length, or a callback's stop)."""


def implements(cb: Callback, hook: str) -> bool:
    """Whether ``cb`` defines ``hook`` itself (the loop calls only the hooks that do)."""
    return getattr(type(cb), hook) is not getattr(Callback, hook)


class ProgressCallback(Callback):
    """Calls ``report(steps_done, steps_total)`` every ``every`` steps and at the end."""

    name = "progress"
    stops = False

    def __init__(self, report: Callable[[int, int], None], *, every: int = 1_000) -> None:
        self._report, self._every = report, every
        self._last = 0

    def on_step(self, run: RunState) -> None:
        # At the first step on or past each multiple of ``every`` (a macro may pass over it).
        if run.t // self._every > self._last // self._every:
            self._report(run.t, run.steps)
        self._last = run.t

    def on_end(self, run: RunState) -> None:
        self._report(run.steps, run.steps)


class CheckAction(Callback):
    """Calls ``check(step, observation, action)`` before each world step; it raises to abort."""

    name = "check"

    def __init__(self, check: Callable[[int, Observation, object], None]) -> None:
        self._check = check

    def on_act(self, run: RunState, action: object) -> None:
        self._check(run.t, run.obs, action)


class StopWhenLearned(Callback):
    """Stops the run at the first step after which the agent's graph holds every rule.

    Nothing after that step changes ``learned_all_at``, so a run stopped here reports the same
    value as a full-length run (the surface's experiment relies on it).
    """

    name = "learned-all"

    def on_step(self, run: RunState) -> bool:
        return run.learned_all_at is None


class ReportEvery(Callback):
    """Every ``every`` steps, calls ``report(steps_done, mean pain so far)``; a ``False``
    answer stops the run (a tuner's pruner asks it this way)."""

    name = "pruned"

    def __init__(self, report: Callable[[int, float], bool], *, every: int) -> None:
        if every < 1:
            raise ValueError(f"every must be at least 1, got {every}")
        self._report, self._every = report, every
        self._last = 0

    def on_start(self, run: RunState) -> None:
        self._last = run.t

    def on_step(self, run: RunState) -> bool:
        # At the first step on or past each multiple of ``every`` (a macro may pass over it).
        passed = run.t // self._every > self._last // self._every
        self._last = run.t
        if not passed or run.t == run.steps:
            return True
        return self._report(run.t, run.mean_pain())


__all__ = [
    "Callback",
    "CheckAction",
    "ProgressCallback",
    "ReportEvery",
    "RunState",
    "StopWhenLearned",
    "implements",
]
