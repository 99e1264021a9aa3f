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

from cogarch.agents import Agent, GraphAgent, capabilities, make_agent
from cogarch.concepts.evaluation import LearnedAllTracker
from cogarch.events import EventSink
from cogarch.run.callbacks import Callback, RunState, implements
from cogarch.run.checkpoint import (
    CheckpointError,
)
from cogarch.run.checkpointing import Checkpoints
from cogarch.run.envelope import Envelope
from cogarch.run.record import Record, score
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import WorldProtocol, open_world, sealed_rules
from cogarch.world.seeding import world_and_agent_rngs


@dataclass
class RunResult:
    """A finished run: the pain trace, the agent (with its graph), and the result record."""

    record: Record
    pain: np.ndarray
    agent: Agent
    world: WorldProtocol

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
    ``callbacks`` observe the run and may stop it (:mod:`cogarch.run.callbacks`).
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

    ``callbacks`` observe the run and may stop it (:mod:`cogarch.run.callbacks`); checkpoint saves
    are one (:class:`Checkpoints`), and a run whose :class:`Checkpoints` has a ``resume``
    continues from that state exactly; ``prepare`` is then not called again (the warm start is
    part of the saved state).
    """
    scenario = spec.world_scenario() if scenario is None else scenario
    world = open_world(scenario, mode=spec.mode)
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
    obs = world.reset(rng=world_rng, steps=steps)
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
        # t counts primitive steps: one per action in a resource world, the steps of each
        # macro in a world whose actions take several (it lists their P_p in ``path``).
        t = first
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
            path = after.path
            if path:
                end = t + len(path)
                if end > steps:
                    raise RuntimeError(
                        f"the world took {len(path)} steps at step {t}, past the run's {steps}"
                    )
                pain[t:end] = path
            else:
                end = t + 1
                pain[t] = sum(after.pains)
            if tracking:
                revision = graph_agent.graph_revision  # type: ignore[union-attr]
                if revision != tracked:
                    tracker.update(graph_agent.concept_graph, revision, end - 1)  # type: ignore[union-attr]
                    tracked = revision
                    tracking = tracker.learned_all_at is None
            if on_stage and after.visible.stage != obs.visible.stage:
                state.obs, state.action, state.t = after, action, end
                for cb in on_stage:
                    cb.on_stage(state)
            obs = after
            t = end
            if on_step:
                state.obs, state.action, state.t = after, action, t
                for cb in on_step:
                    if cb.on_step(state) is False:
                        stopped_by = cb
                if stopped_by is not None:
                    break
        state.obs, state.t = obs, t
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
        # What ran: every parameter as resolved (scenario block, preset, overrides); None for
        # an agent the caller built, whose parameters are its own.
        overrides=spec.set_params(),
        params=None if params is None else params.model_dump(mode="json"),
        world=world.summary(),
    )
    return RunResult(record=record, pain=pain[:ran], agent=agent, world=world)
