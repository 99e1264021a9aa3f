"""Run one agent on one scenario and score it: the loop every command shares.

Seeding: one ``numpy.random.SeedSequence(seed)`` per run, spawned into the world's generator and
the agent's, so the same scenario, seed and agent give the same run bit for bit.
"""

from __future__ import annotations

import io
import pickle
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import networkx as nx
import numpy as np

from cogarch.agents import Agent, GraphAgent, capabilities, make_agent
from cogarch.callbacks import Callback, RunState, implements
from cogarch.checkpoint import (
    Checkpoint,
    CheckpointError,
    read_checkpoint,
    run_binding,
    write_checkpoint,
)
from cogarch.concepts.graph import pain_id
from cogarch.evaluation import LearnedAllTracker
from cogarch.events import EventSink, PainReading, StepEvent, describe_outcome, stored_why
from cogarch.record import OUTCOME_KEYS as OUTCOME_KEYS  # re-exported
from cogarch.record import TIMING_KEYS as TIMING_KEYS  # re-exported
from cogarch.record import Record as Record  # re-exported
from cogarch.record import score
from cogarch.runspec import RunSpec
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import Knowledge, Observation, World, sealed_rules
from cogarch.world.seeding import world_and_agent_rngs as world_and_agent_rngs  # re-exported


@dataclass
class RunResult:
    """A finished run: the pain trace, the agent (with its graph), and the result record."""

    record: Record
    pain: np.ndarray
    agent: Agent
    world: World

    @property
    def graph(self) -> nx.DiGraph | None:
        return capabilities(self.agent).graph_of(self.agent)


def run(
    scenario: Scenario,
    agent: str | Agent,
    *,
    mode: Mode | None = None,
    steps: int | None = None,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    emit: EventSink | None = None,
    prepare: Callable[[Agent], None] | None = None,
    callbacks: Sequence[Callback] = (),
) -> RunResult:
    """Run ``agent`` (a spec ``NAME[@PRESET]`` or a built agent) and return the scored result.

    ``prepare`` is called once after ``reset`` (e.g. to warm-start the agent's graph);
    ``callbacks`` observe the run and may stop it (:mod:`cogarch.callbacks`).
    """
    if isinstance(agent, str):
        spec = RunSpec.build(
            scenario, agent=agent, mode=mode, seed=seed, steps=steps, overrides=overrides
        )
    else:
        if overrides:
            raise ValueError("overrides apply to agents built by name, not to a built agent")
        spec = RunSpec.of_built_agent(scenario, agent.name, mode=mode, seed=seed, steps=steps)
    return run_spec(
        spec,
        scenario=scenario,
        agent=None if isinstance(agent, str) else agent,
        emit=emit,
        prepare=prepare,
        callbacks=callbacks,
    )


class TraceMark(Protocol):
    """A trace sink that can say how far it got (for a checkpoint to continue it from there)."""

    def mark(self) -> dict[str, int]: ...


@dataclass
class Checkpoints(Callback):
    """Saves the run's whole state to ``path`` at step 0 and every ``every`` steps; with
    ``resume``, the run continues from that checkpoint instead of starting.

    ``binding`` (:func:`cogarch.checkpoint.run_binding`) ties each file to this run; ``trace``,
    when the run writes a trace file, records its length in each checkpoint; ``resume`` is the
    checkpoint to continue from (read and verified by :func:`cogarch.checkpoint.read_checkpoint`).
    """

    path: Path
    every: int
    binding: dict[str, Any]
    resume: Checkpoint | None = None
    trace: TraceMark | None = None
    written: int = field(default=0, init=False)  # checkpoints written by this process
    name = "checkpoint"

    @classmethod
    def at(
        cls,
        path: Path,
        spec: RunSpec,
        *,
        every: int,
        resume: Path | None = None,
        extra: Mapping[str, Any] | None = None,
    ) -> Checkpoints:
        """Checkpoints of ``spec``'s run to ``path``; continuing from ``resume`` if given
        (verified against the run: another run's or a damaged file is a CheckpointError)."""
        binding = run_binding(spec, dict(extra or {}))
        found = None if resume is None else read_checkpoint(resume, binding=binding)
        return cls(path=Path(path), every=every, binding=binding, resume=found)

    def restore(self, shared: Mapping[str, object]) -> tuple[Any, ...]:
        """The state saved in ``resume``: (world, agent, tracker, observation, pain, step)."""
        assert self.resume is not None
        try:
            state = _Unpickler(io.BytesIO(self.resume.state), shared).load()
        except Exception as exc:  # signed by us, yet unreadable: say so, never a traceback
            raise CheckpointError(f"{self.path}: cannot restore the run's state: {exc}") from None
        if not isinstance(state, tuple) or len(state) != 6:
            raise CheckpointError(
                f"{self.path}: cannot restore the run's state: unexpected contents"
            )
        return state

    def on_start(self, run: RunState) -> None:
        if self.resume is None:
            self._save(run, elapsed=0.0)

    def on_step(self, run: RunState) -> None:
        if run.t % self.every == 0 and run.t < run.steps:
            self._save(run, elapsed=run.elapsed())

    def _save(self, run: RunState, *, elapsed: float) -> None:
        t = run.t
        state = (run.world, run.agent, run.tracker, run.obs, run.pain[:t].copy(), t)
        try:
            data = _dump_state(state, run.shared)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            raise CheckpointError(
                f"agent {run.spec.label!r} cannot be checkpointed: its state cannot be saved "
                f"({exc})"
            ) from None
        header = {
            "step": t,
            "run": self.binding,
            "elapsed": elapsed,
            "trace": None if self.trace is None else self.trace.mark(),
        }
        write_checkpoint(self.path, header=header, state=data)
        self.written += 1


class _Pickler(pickle.Pickler):
    """Pickles the run's state; objects rebuilt from the spec are saved by name only."""

    def __init__(self, fh: io.BytesIO, shared: Mapping[str, object]) -> None:
        super().__init__(fh, protocol=pickle.HIGHEST_PROTOCOL)
        self._ids = {id(o): name for name, o in shared.items() if o is not None}

    def persistent_id(self, obj: object) -> str | None:
        return self._ids.get(id(obj))


class _Unpickler(pickle.Unpickler):
    def __init__(self, fh: io.BytesIO, shared: Mapping[str, object]) -> None:
        super().__init__(fh)
        self._shared = shared

    def persistent_load(self, pid: object) -> object:
        if not isinstance(pid, str) or self._shared.get(pid) is None:
            raise pickle.UnpicklingError(f"unknown shared object {pid!r}")
        return self._shared[pid]


def _dump_state(state: tuple[Any, ...], shared: Mapping[str, object]) -> bytes:
    """The run's state as bytes; the seal is lifted (the runner pickles, not the agent)."""
    fh = io.BytesIO()
    with sealed_rules(False):
        _Pickler(fh, shared).dump(state)
    return fh.getvalue()


def run_spec(
    spec: RunSpec,
    *,
    scenario: Scenario | None = None,
    agent: Agent | None = None,
    emit: EventSink | None = None,
    prepare: Callable[[Agent], None] | None = None,
    callbacks: Sequence[Callback] = (),
) -> RunResult:
    """Run ``spec`` (``scenario`` saves rebuilding it; ``agent`` replaces the registry's).

    ``callbacks`` observe the run and may stop it (:mod:`cogarch.callbacks`); checkpoint saves
    are one (:class:`Checkpoints`), and a run whose :class:`Checkpoints` has a ``resume``
    continues from that state exactly; ``prepare`` is then not called again (the warm start is
    part of the saved state).
    """
    scenario = spec.world_scenario() if scenario is None else scenario
    world = World(scenario, mode=spec.mode)
    steps, seed = spec.steps, spec.seed
    params = None
    if agent is None:
        params = spec.params(scenario)
        agent = make_agent(spec.agent, params=params, rules=world.rules)
    caps = capabilities(agent)
    saves = [cb for cb in callbacks if isinstance(cb, Checkpoints)]
    if saves and not caps.checkpoints:
        raise CheckpointError(
            f"agent {spec.label!r} cannot be checkpointed: {caps.checkpoint_refusal}"
        )
    resume = next((cb for cb in saves if cb.resume is not None), None)
    world_rng, agent_rng = world_and_agent_rngs(seed)
    obs = world.reset(rng=world_rng)
    # The agent is told the run's length (a learner's schedule may span the run).
    knowledge = replace(world.knowledge(), steps=steps)
    envelope = None if emit is None else Envelope(knowledge, agent.name, emit)
    shared = {"scenario": scenario, "rules": world.rules, "knowledge": knowledge,
              "envelope": envelope}
    pain = np.empty(steps, dtype=float)
    first, elapsed_before = 0, 0.0
    if resume is not None:
        world, agent, tracker, obs, done, first = resume.restore(shared)
        pain[:first] = done
        elapsed_before = float(resume.resume.header.get("elapsed", 0.0))  # type: ignore[union-attr]
    else:
        tracker = LearnedAllTracker(world.rules) if isinstance(agent, GraphAgent) else None
    graph_agent = agent if isinstance(agent, GraphAgent) else None
    state = RunState(spec=spec, scenario=scenario, world=world, agent=agent, tracker=tracker,
                     pain=pain, obs=obs, t=first, shared=shared, elapsed_before=elapsed_before)
    on_act = [cb for cb in callbacks if implements(cb, "on_act")]
    on_stage = [cb for cb in callbacks if implements(cb, "on_stage")]
    on_step = [cb for cb in callbacks if implements(cb, "on_step")]
    stopped_by: Callback | None = None
    # A learner may not read the rules: the table is sealed from its reset to the last step.
    with sealed_rules(not caps.privileged):
        if resume is None:
            agent.reset(
                knowledge=knowledge,
                rng=agent_rng,
                emit=None if envelope is None else envelope.collect,
            )
            if prepare is not None:
                prepare(agent)
            if graph_agent is not None and tracker is not None:
                # a warm start may hand it a complete graph: learned at step 0
                tracker.update(graph_agent.concept_graph, graph_agent.graph_revision, 0)
        for cb in callbacks:
            cb.on_start(state)
        act, learn, step = agent.act, agent.learn, world.step
        # The tracker re-checks the graph only when its revision moved and not at all once it
        # has found learned_all_at; reading the revision here first saves a call per step.
        tracking = tracker is not None and tracker.learned_all_at is None
        tracked: int | None = None  # the revision last handed to the tracker in this loop
        state.started = time.perf_counter()
        t = first - 1
        for t in range(first, steps):
            action = act(obs)
            if on_act:
                state.obs, state.t = obs, t
                for cb in on_act:
                    cb.on_act(state, action)
            after = step(action)
            learn(obs, action, after)
            if envelope is not None:
                envelope.send(obs, action, after)
            pain[t] = sum(after.pains)
            if tracking:
                revision = graph_agent.graph_revision  # type: ignore[union-attr]
                if revision != tracked:
                    tracker.update(graph_agent.concept_graph, revision, t)  # type: ignore[union-attr]
                    tracked = revision
                    tracking = tracker.learned_all_at is None
            if on_stage and after.visible.stage != obs.visible.stage:
                state.obs, state.action, state.t = after, action, t + 1
                for cb in on_stage:
                    cb.on_stage(state)
            obs = after
            if on_step:
                state.obs, state.action, state.t = after, action, t + 1
                for cb in on_step:
                    if cb.on_step(state) is False:
                        stopped_by = cb
                if stopped_by is not None:
                    break
        state.obs, state.t = obs, t + 1
    elapsed = state.elapsed()
    for cb in callbacks:
        cb.on_end(state)
    ran = state.t
    record = score(
        scenario=scenario,
        agent=spec.label,
        mode=world.mode,
        seed=seed,
        pain=pain if ran == steps else pain[:ran],
        learned_all_at=state.learned_all_at,
        graph=caps.graph_of(agent),
        elapsed=elapsed,
        planned_steps=None if stopped_by is None else steps,
        stopped_by=None if stopped_by is None else stopped_by.name,
    )
    if set_params := spec.set_params():
        record["overrides"] = set_params
    # What ran: every parameter as resolved (scenario block, preset, overrides); None for an
    # agent the caller built, whose parameters are its own.
    record["params"] = None if params is None else params.model_dump(mode="json")
    return RunResult(record=record, pain=pain[:ran], agent=agent, world=world)


class Envelope:
    """Fills each step's event envelope (step, agent, action, outcome) for the agent.

    An agent emits at most one :class:`StepEvent` per step with what only it knows (reason,
    pains, plan, learned, ...); one that emits nothing still gets a plain event. An event
    without pains gets the primitive pains the agent acted on, with their thresholds; its own
    ``why`` is stored as :func:`~cogarch.events.stored_why` has it (one line, clipped).
    """

    def __init__(self, knowledge: Knowledge, agent: str, sink: EventSink) -> None:
        self._k, self._agent, self._sink = knowledge, agent, sink
        self._pending: list[StepEvent] = []

    def collect(self, event: StepEvent) -> None:
        self._pending.append(event)

    def send(self, before: Observation, action: int, after: Observation) -> None:
        k, pending = self._k, self._pending
        if len(pending) > 1:
            raise ValueError(
                f"agent {self._agent!r} emitted {len(pending)} events at step {before.step}, "
                "expected at most one"
            )
        base = pending[0] if pending else StepEvent()
        if isinstance(base.why, str) and base.why and (why := stored_why(base.why)) != base.why:
            base = replace(base, why=why)
        if not base.pains:  # the primitive pains it acted on, for every agent's trace
            base = replace(base, pains=tuple(
                PainReading(pain_id(n), float(v), True, t)
                for n, v, t in zip(k.pains, before.pains, k.pain_thresholds, strict=True)
            ))
        pending.clear()
        self._sink(
            replace(
                base,
                step=before.step,
                agent=self._agent,
                action=k.label(action),
                outcome=describe_outcome(k, after),
            )
        )
