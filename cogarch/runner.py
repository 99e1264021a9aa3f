"""Run one agent on one scenario and score it: the loop every command shares.

Seeding: one ``numpy.random.SeedSequence(seed)`` per run, spawned into the world's generator and
the agent's, so the same scenario, seed and agent give the same run bit for bit.
"""

from __future__ import annotations

import io
import pickle
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import networkx as nx
import numpy as np

from cogarch import __version__
from cogarch.agents import Agent, GraphAgent, agent_entry, make_agent
from cogarch.checkpoint import (
    Checkpoint,
    CheckpointError,
    read_checkpoint,
    run_binding,
    write_checkpoint,
)
from cogarch.concepts.graph import pain_id
from cogarch.evaluation import LearnedAllTracker
from cogarch.events import EventSink, PainReading, StepEvent, describe_outcome
from cogarch.metrics import converged_at, moving_average, sample_curve, tail_pain
from cogarch.runspec import RunSpec
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import Knowledge, Observation, World, sealed_rules
from cogarch.world.seeding import agent_rng_pair as agent_rng_pair  # re-exported

#: Called as ``progress(steps_done, steps_total)`` every ``PROGRESS_EVERY`` steps.
Progress = Callable[[int, int], None]
PROGRESS_EVERY = 1_000
#: A result record (reference section 7): plain JSON-able data.
Record = dict[str, Any]
#: Keys of a result that depend on timing; everything else is deterministic.
TIMING_KEYS = ("steps_per_second", "elapsed_seconds")
#: A result's scalar outcome, in the order the run summary and a sweep's summary.csv list it.
OUTCOME_KEYS = (
    "seed",
    "steps",
    "learned_all_at",
    "converged_at",
    "tail_pain",
    "mean_pain",
    "threshold",
)


@dataclass
class RunResult:
    """A finished run: the pain trace, the agent (with its graph), and the result record."""

    record: Record
    pain: np.ndarray
    agent: Agent
    world: World

    @property
    def graph(self) -> nx.DiGraph | None:
        return getattr(self.agent, "concept_graph", None)


def run(
    scenario: Scenario,
    agent: str | Agent,
    *,
    mode: Mode | None = None,
    steps: int | None = None,
    seed: int | None = None,
    overrides: Mapping[str, Any] | None = None,
    emit: EventSink | None = None,
    progress: Progress | None = None,
    prepare: Callable[[Agent], None] | None = None,
) -> RunResult:
    """Run ``agent`` (a spec ``NAME[@PRESET]`` or a built agent) and return the scored result.

    ``prepare`` is called once after ``reset`` (e.g. to warm-start the agent's graph).
    """
    if isinstance(agent, str):
        spec = RunSpec.build(
            scenario, agent=agent, mode=mode, seed=seed, steps=steps, overrides=overrides
        )
    else:
        if overrides:
            raise ValueError("overrides apply to agents built by name, not to a built agent")
        spec = RunSpec.built(scenario, agent.name, mode=mode, seed=seed, steps=steps)
    return run_spec(
        spec,
        scenario=scenario,
        agent=None if isinstance(agent, str) else agent,
        emit=emit,
        progress=progress,
        prepare=prepare,
    )


#: Called before each world step with the step index, observation and chosen action; raises to
#: stop the run (the contract checker's hook).
StepCheck = Callable[[int, Observation, object], None]


class TraceMark(Protocol):
    """A trace sink that can say how far it got (for a checkpoint to continue it from there)."""

    def mark(self) -> dict[str, int]: ...


@dataclass
class Checkpoints:
    """Where and how often :func:`run_spec` saves the run's state, and what it continues from.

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


def _load_state(data: bytes, shared: Mapping[str, object], where: Path) -> tuple[Any, ...]:
    try:
        state = _Unpickler(io.BytesIO(data), shared).load()
    except Exception as exc:  # signed by us, yet unreadable: say so, never a traceback
        raise CheckpointError(f"{where}: cannot restore the run's state: {exc}") from None
    if not isinstance(state, tuple) or len(state) != 6:
        raise CheckpointError(f"{where}: cannot restore the run's state: unexpected contents")
    return state


def run_spec(
    spec: RunSpec,
    *,
    scenario: Scenario | None = None,
    agent: Agent | None = None,
    emit: EventSink | None = None,
    progress: Progress | None = None,
    prepare: Callable[[Agent], None] | None = None,
    check: StepCheck | None = None,
    checkpoints: Checkpoints | None = None,
) -> RunResult:
    """Run ``spec`` (``scenario`` saves rebuilding it; ``agent`` replaces the registry's).

    With ``checkpoints`` the whole state is saved every ``checkpoints.every`` steps (and at step
    0), and a run given ``checkpoints.resume`` continues from it exactly; ``prepare`` is then
    not called again (the warm start is part of the saved state).
    """
    scenario = spec.world_scenario() if scenario is None else scenario
    world = World(scenario, mode=spec.mode)
    steps, seed = spec.steps, spec.seed
    if agent is None:
        agent = make_agent(spec.agent, params=spec.params(scenario), rules=world.rules)
        privileged = agent_entry(spec.agent).privileged
    else:
        privileged = bool(getattr(agent, "privileged", False))
    if checkpoints is not None and not getattr(agent, "checkpoints", True):
        raise CheckpointError(
            f"agent {spec.label!r} cannot be checkpointed: "
            f"{getattr(agent, 'checkpoint_refusal', 'it does not support checkpoints')}"
        )
    world_rng, agent_rng = agent_rng_pair(seed)
    obs = world.reset(rng=world_rng)
    # The agent is told the run's length (a learner's schedule may span the run).
    knowledge = replace(world.knowledge(), steps=steps)
    envelope = None if emit is None else Envelope(knowledge, agent.name, emit)
    shared = {"scenario": scenario, "rules": world.rules, "knowledge": knowledge,
              "envelope": envelope}
    pain = np.empty(steps, dtype=float)
    first, elapsed_before = 0, 0.0
    resume = None if checkpoints is None else checkpoints.resume
    if resume is not None:
        world, agent, tracker, obs, done, first = _load_state(
            resume.state, shared, checkpoints.path  # type: ignore[union-attr]
        )
        pain[:first] = done
        elapsed_before = float(resume.header.get("elapsed", 0.0))
    else:
        tracker = LearnedAllTracker(world.rules) if isinstance(agent, GraphAgent) else None
    graph_agent = agent if isinstance(agent, GraphAgent) else None

    def save(t: int, elapsed: float) -> None:
        """Checkpoint the state after ``t`` steps (``checkpoints`` is set)."""
        assert checkpoints is not None
        try:
            state = _dump_state((world, agent, tracker, obs, pain[:t].copy(), t), shared)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            raise CheckpointError(
                f"agent {spec.label!r} cannot be checkpointed: its state cannot be saved ({exc})"
            ) from None
        header = {
            "step": t,
            "run": checkpoints.binding,
            "elapsed": elapsed,
            "trace": None if checkpoints.trace is None else checkpoints.trace.mark(),
        }
        write_checkpoint(checkpoints.path, header=header, state=state)
        checkpoints.written += 1

    every = checkpoints.every if checkpoints is not None else 0
    next_save = (first // every + 1) * every if every > 0 else steps + 1
    # A learner may not read the rules: the table is sealed from its reset to the last step.
    with sealed_rules(not privileged):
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
            if checkpoints is not None:
                save(0, 0.0)
        act, learn, step = agent.act, agent.learn, world.step
        start = time.perf_counter()
        for t in range(first, steps):
            action = act(obs)
            if check is not None:
                check(t, obs, action)
            after = step(action)
            learn(obs, action, after)
            if envelope is not None:
                envelope.send(obs, action, after)
            pain[t] = sum(after.pains)
            if tracker is not None:
                tracker.update(graph_agent.concept_graph, graph_agent.graph_revision, t)  # type: ignore[union-attr]
            obs = after
            if progress is not None and (t + 1) % PROGRESS_EVERY == 0:
                progress(t + 1, steps)
            if t + 1 == next_save:
                if t + 1 < steps:
                    save(t + 1, elapsed_before + time.perf_counter() - start)
                next_save += every
    elapsed = elapsed_before + time.perf_counter() - start
    if progress is not None:
        progress(steps, steps)
    record = score(
        scenario=scenario,
        agent=spec.label,
        mode=world.mode,
        seed=seed,
        pain=pain,
        learned_all_at=None if tracker is None else tracker.learned_all_at,
        graph=getattr(agent, "concept_graph", None),
        elapsed=elapsed,
    )
    if spec.overrides:
        record["overrides"] = dict(spec.overrides)
    return RunResult(record=record, pain=pain, agent=agent, world=world)


class Envelope:
    """Fills each step's event envelope (step, agent, action, outcome) for the agent.

    An agent emits at most one :class:`StepEvent` per step with what only it knows (reason,
    pains, plan, learned, ...); one that emits nothing still gets a plain event. An event
    without pains gets the primitive pains the agent acted on, with their thresholds.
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


def score(
    *,
    scenario: Scenario,
    agent: str,
    mode: Mode,
    seed: int,
    pain: np.ndarray,
    learned_all_at: int | None,
    graph: nx.DiGraph | None,
    elapsed: float,
) -> Record:
    """The result record of reference section 7."""
    threshold = sum(p.threshold for p in scenario.pains.values())
    avg = moving_average(pain)
    steps = len(pain)
    return {
        "scenario": scenario.name,
        "agent": agent,
        "mode": mode,
        "seed": seed,
        "steps": steps,
        "learned_all_at": learned_all_at,
        "converged_at": converged_at(avg, threshold),
        "tail_pain": round(tail_pain(pain), 6),
        "mean_pain": round(float(pain.mean()), 6),
        "threshold": threshold,
        "steps_per_second": round(steps / elapsed, 1) if elapsed > 0 else None,
        "elapsed_seconds": round(elapsed, 3),
        "pain_moving_average": sample_curve(avg),
        "graph": None
        if graph is None
        else {"nodes": graph.number_of_nodes(), "edges": graph.number_of_edges()},
        "version": __version__,
    }
