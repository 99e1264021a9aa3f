"""Run one agent on one scenario and score it: the loop every command shares.

Seeding: one ``numpy.random.SeedSequence(seed)`` per run, spawned into the world's generator and
the agent's, so the same scenario, seed and agent give the same run bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import networkx as nx
import numpy as np

from cogarch.agents import Agent, AgentParams, GraphAgent, capabilities, make_agent
from cogarch.agents.base import Capabilities
from cogarch.concepts.evaluation import LearnedAllTracker
from cogarch.events import EventSink
from cogarch.run.callbacks import Callback, RunState, implements
from cogarch.run.checkpoint import CheckpointError
from cogarch.run.checkpointing import Checkpoints
from cogarch.run.envelope import Envelope
from cogarch.run.pain import CurveSink, PainSummary
from cogarch.run.record import Record, score
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import Knowledge, World, WorldProtocol, open_world, sealed_rules
from cogarch.world.seeding import world_and_agent_rngs


@dataclass
class RunResult:
    """A finished run: the agent (with its graph), the world, the result record, the sum of
    its pain, and the pain series when the run kept it (``keep_pain=True``; else None: runs
    keep a bounded summary, :mod:`cogarch.run.pain`)."""

    record: Record
    pain: np.ndarray | None
    agent: Agent
    world: WorldProtocol
    #: The pain summed over the steps run (the bits of ``pain.sum()`` up to
    #: :data:`~cogarch.run.pain.CHUNK` steps).
    pain_total: float = 0.0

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
    keep_pain: bool = False,
) -> RunResult:
    """Run ``agent`` (a spec ``NAME[@PRESET]`` or a built agent) and return the scored result.

    ``prepare`` is called once after ``reset`` (e.g. to warm-start the agent's graph);
    ``callbacks`` observe the run and may stop it (:mod:`cogarch.run.callbacks`);
    ``keep_pain`` keeps the pain series in :attr:`RunResult.pain` (8 bytes a step).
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
        keep_pain=keep_pain,
    )


def run_spec(
    spec: RunSpec,
    *,
    scenario: Scenario | None = None,
    agent: Agent | None = None,
    emit: EventSink | None = None,
    prepare: Callable[[Agent], None] | None = None,
    callbacks: Sequence[Callback] = (),
    keep_pain: bool = False,
    curve: CurveSink | None = None,
) -> RunResult:
    """Run ``spec`` (``scenario`` saves rebuilding it; ``agent`` replaces the registry's).

    ``callbacks`` observe the run and may stop it (:mod:`cogarch.run.callbacks`); checkpoint saves
    are one (:class:`Checkpoints`), and a run whose :class:`Checkpoints` has a ``resume``
    continues from that state exactly; ``prepare`` is then not called again (the warm start is
    part of the saved state). The run keeps a bounded summary of its pain
    (:mod:`cogarch.run.pain`); ``keep_pain`` keeps the series too, and ``curve`` receives it
    as it goes (``cogarch run --curve``).

    Three parts, as Stable-Baselines3 splits ``_setup_learn`` from ``learn``: :func:`_start`
    builds the run, :func:`_loop` steps it, :func:`_score` scores it.
    """
    started = _start(spec, scenario=scenario, agent=agent, emit=emit, callbacks=callbacks,
                     keep_pain=keep_pain, curve=curve)
    # A learner may not read the rules: the table is sealed from its reset to the last step.
    with sealed_rules(not started.caps.privileged):
        _begin(started, prepare)
        stopped_by = _loop(started)
    return _score(started, stopped_by)


@dataclass
class _Run:
    """A run between :func:`_start` and :func:`_score`: what the loop needs, built once."""

    spec: RunSpec
    params: AgentParams | None
    caps: Capabilities
    knowledge: Knowledge
    envelope: Envelope | None
    state: RunState
    callbacks: Sequence[Callback]
    agent_rng: np.random.Generator
    resumed: bool
    #: The revision last handed to the tracker (saves a call per step while it stays).
    tracked: int | None = None


def _start(
    spec: RunSpec,
    *,
    scenario: Scenario | None,
    agent: Agent | None,
    emit: EventSink | None,
    callbacks: Sequence[Callback],
    keep_pain: bool,
    curve: CurveSink | None,
) -> _Run:
    """The run's world, agent, pain summary and callback state, fresh or from a checkpoint."""
    scenario = spec.world_scenario() if scenario is None else scenario
    world = open_world(scenario, mode=spec.mode)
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
    world_rng, agent_rng = world_and_agent_rngs(spec.seed)
    obs = world.reset(rng=world_rng, steps=spec.steps)
    # The agent is told the run's length (a learner's schedule may span the run).
    knowledge = replace(world.knowledge(), steps=spec.steps)
    envelope = None if emit is None else Envelope(knowledge, agent.name, emit)
    shared = {"scenario": scenario, "rules": world.rules, "knowledge": knowledge,
              "envelope": envelope}
    first, elapsed_before = 0, 0.0
    if resume is not None:
        world, agent, tracker, obs, summary, first = resume.restore(shared)
        summary.resume(sink=curve)
        elapsed_before = float(resume.resume.header.get("elapsed", 0.0))  # type: ignore[union-attr]
    else:
        tracker = LearnedAllTracker(world.rules) if isinstance(agent, GraphAgent) else None
        open_ended = any(cb.stops for cb in callbacks if implements(cb, "on_step"))
        summary = PainSummary(planned=spec.steps, open_ended=open_ended, keep=keep_pain,
                              sink=curve,
                              threshold=sum(p.threshold for p in scenario.pains.values()))
    state = RunState(spec=spec, scenario=scenario, world=world, agent=agent, tracker=tracker,
                     pain=summary, obs=obs, t=first, shared=shared,
                     elapsed_before=elapsed_before)
    return _Run(spec=spec, params=params, caps=caps, knowledge=knowledge, envelope=envelope,
                state=state, callbacks=callbacks, agent_rng=agent_rng,
                resumed=resume is not None)


def _begin(run: _Run, prepare: Callable[[Agent], None] | None) -> None:
    """Reset (and warm-start) the agent of a fresh run; tell every callback the run starts."""
    state, agent = run.state, run.state.agent
    if not run.resumed:
        envelope = run.envelope
        agent.reset(knowledge=run.knowledge, rng=run.agent_rng,
                    emit=None if envelope is None else envelope.collect)
        if prepare is not None:
            prepare(agent)
        if isinstance(agent, GraphAgent) and state.tracker is not None:
            # a warm start may hand it a complete graph: learned at step 0
            state.tracker.update(agent.concept_graph, agent.graph_revision, 0)
    for cb in run.callbacks:
        cb.on_start(state)


def _loop(run: _Run) -> Callback | None:
    """Step the run to its length, a buffer of pain at a time; the callback that stopped it."""
    state, summary, steps = run.state, run.state.pain, run.spec.steps
    hooks = ("on_act", "on_stage", "on_step")
    plain = run.envelope is None and not any(implements(cb, h) for cb in run.callbacks
                                             for h in hooks)
    state.started = time.perf_counter()
    stopped_by = None
    if not isinstance(state.world, World):  # actions may take several steps (Crafter)
        stopped_by = _macro_steps(run)
        summary.fold(state.t - summary.start)
    while state.t < steps and stopped_by is None:  # the resource world: a step an action
        end = min(steps, summary.start + len(summary.buf))
        if plain:
            _plain_steps(run, end)
        else:
            stopped_by = _steps(run, end)
        summary.fold(state.t - summary.start)
    if stopped_by is not None and not stopped_by.stops:
        raise ValueError(f"callback {stopped_by.name!r} stopped the run, yet its stops is False")
    return stopped_by


def _plain_steps(run: _Run, end: int) -> None:
    """:func:`_steps` for a run without per-step callbacks or trace: the same steps, fewer
    checks (the world step plus this loop is the benchmark's baseline)."""
    state = run.state
    agent, tracker, buf, start = state.agent, state.tracker, state.pain.buf, state.pain.start
    graph_agent = agent if isinstance(agent, GraphAgent) else None
    act, learn, step = agent.act, agent.learn, state.world.step
    tracking = tracker is not None and tracker.learned_all_at is None
    tracked, obs, j = run.tracked, state.obs, state.t - start - 1
    for j in range(state.t - start, end - start):
        after = step(action := act(obs))
        learn(obs, action, after)
        buf[j] = sum(after.pains)
        if tracking and graph_agent.graph_revision != tracked:  # type: ignore[union-attr]
            tracked = graph_agent.graph_revision  # type: ignore[union-attr]
            tracker.update(graph_agent.concept_graph, tracked, start + j)  # type: ignore[union-attr]
            tracking = tracker.learned_all_at is None  # type: ignore[union-attr]
        obs = after
    state.obs, state.t, run.tracked = obs, start + j + 1, tracked


def _steps(run: _Run, end: int) -> Callback | None:
    """Steps ``run.state.t`` to ``end - 1`` (within one pain buffer): the hot loop."""
    state, envelope = run.state, run.envelope
    agent, tracker, buf, start = state.agent, state.tracker, state.pain.buf, state.pain.start
    graph_agent = agent if isinstance(agent, GraphAgent) else None
    on_act, on_stage, on_step = (
        [cb for cb in run.callbacks if implements(cb, hook)]
        for hook in ("on_act", "on_stage", "on_step")
    )
    act, learn, step = agent.act, agent.learn, state.world.step
    # The tracker re-checks the graph only when its revision moved and not at all once it has
    # found learned_all_at; reading the revision here first saves a call per step.
    tracking = tracker is not None and tracker.learned_all_at is None
    tracked, obs, stopped_by, j = run.tracked, state.obs, None, state.t - start - 1
    for j in range(state.t - start, end - start):
        action = act(obs)
        if on_act:
            state.obs, state.t = obs, start + j
            for cb in on_act:
                cb.on_act(state, action)
        after = step(action)
        learn(obs, action, after)
        if envelope is not None:
            envelope.send(obs, action, after)
        buf[j] = sum(after.pains)
        if tracking:
            revision = graph_agent.graph_revision  # type: ignore[union-attr]
            if revision != tracked:
                tracker.update(graph_agent.concept_graph, revision, start + j)  # type: ignore[union-attr]
                tracked = revision
                tracking = tracker.learned_all_at is None  # type: ignore[union-attr]
        if on_stage and after.visible.stage != obs.visible.stage:
            state.obs, state.action, state.t = after, action, start + j + 1
            for cb in on_stage:
                cb.on_stage(state)
        obs = after
        if on_step:
            state.obs, state.action, state.t = after, action, start + j + 1
            for cb in on_step:
                if cb.on_step(state) is False:
                    stopped_by = cb
            if stopped_by is not None:
                break
    state.obs, state.t, run.tracked = obs, start + j + 1, tracked
    return stopped_by


def _macro_steps(run: _Run) -> Callback | None:
    """The loop of a world whose actions may take several primitive steps (Crafter's macros):
    ``t`` counts primitive steps, and each action's P_p after each of its steps (its
    observation's ``path``) go into the pain buffer, folded whenever it is full."""
    state, envelope, summary, steps = run.state, run.envelope, run.state.pain, run.spec.steps
    agent, tracker, buf = state.agent, state.tracker, summary.buf
    graph_agent = agent if isinstance(agent, GraphAgent) else None
    on_act, on_stage, on_step = (
        [cb for cb in run.callbacks if implements(cb, hook)]
        for hook in ("on_act", "on_stage", "on_step")
    )
    act, learn, step = agent.act, agent.learn, state.world.step
    tracking = tracker is not None and tracker.learned_all_at is None
    tracked, obs, stopped_by, t = run.tracked, state.obs, None, state.t
    while t < steps:
        action = act(obs)
        if on_act:
            state.obs, state.t = obs, t
            for cb in on_act:
                cb.on_act(state, action)
        after = step(action)
        learn(obs, action, after)
        if envelope is not None:
            envelope.send(obs, action, after)
        path = after.path or (sum(after.pains),)
        end = t + len(path)
        if end > steps:
            raise RuntimeError(
                f"the world took {len(path)} steps at step {t}, past the run's {steps}"
            )
        for value in path:
            if t - summary.start == len(buf):  # the buffer is full: fold it, start again
                summary.fold(len(buf))
            buf[t - summary.start] = value
            t += 1
        if tracking:
            revision = graph_agent.graph_revision  # type: ignore[union-attr]
            if revision != tracked:
                tracker.update(graph_agent.concept_graph, revision, end - 1)  # type: ignore[union-attr]
                tracked = revision
                tracking = tracker.learned_all_at is None  # type: ignore[union-attr]
        if on_stage and after.visible.stage != obs.visible.stage:
            state.obs, state.action, state.t = after, action, end
            for cb in on_stage:
                cb.on_stage(state)
        obs = after
        if on_step:
            state.obs, state.action, state.t = after, action, t
            for cb in on_step:
                if cb.on_step(state) is False:
                    stopped_by = cb
            if stopped_by is not None:
                break
    state.obs, state.t, run.tracked = obs, t, tracked
    return stopped_by


def _score(run: _Run, stopped_by: Callback | None) -> RunResult:
    """The record of the steps that ran (every callback told the run ended)."""
    state, spec = run.state, run.spec
    elapsed = state.elapsed()
    for cb in run.callbacks:
        cb.on_end(state)
    summary = state.pain
    record = score(
        scenario=state.scenario,
        agent=spec.label,
        mode=state.world.mode,
        seed=spec.seed,
        pain=summary,
        learned_all_at=state.learned_all_at,
        graph=run.caps.graph_of(state.agent),
        elapsed=elapsed,
        planned_steps=None if stopped_by is None else spec.steps,
        stopped_by=None if stopped_by is None else stopped_by.name,
        # What ran: every parameter as resolved (scenario block, preset, overrides); None for
        # an agent the caller built, whose parameters are its own.
        overrides=spec.set_params(),
        params=None if run.params is None else run.params.model_dump(mode="json"),
        world=state.world.summary(),
    )
    pain = summary.series() if summary.keep else None
    return RunResult(record=record, pain=pain, agent=state.agent, world=state.world,
                     pain_total=summary.total())
