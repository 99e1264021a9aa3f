"""Run one agent on one scenario and score it: the loop every command shares.

Seeding: one ``numpy.random.SeedSequence(seed)`` per run, spawned into the world's generator and
the agent's, so the same scenario, seed and agent give the same run bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import networkx as nx
import numpy as np

from cogarch import __version__
from cogarch.agents import Agent, agent_params, make_agent
from cogarch.evaluation import LearnedAllTracker
from cogarch.events import EventSink
from cogarch.metrics import converged_at, moving_average, sample_curve, tail_pain
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import World

#: Called as ``progress(steps_done, steps_total)`` every ``PROGRESS_EVERY`` steps.
Progress = Callable[[int, int], None]
PROGRESS_EVERY = 1_000
#: Keys of a result that depend on timing; everything else is deterministic.
TIMING_KEYS = ("steps_per_second", "elapsed_seconds")


@dataclass
class RunResult:
    """A finished run: the pain trace, the agent (with its graph), and the result record."""

    record: dict[str, Any]
    pain: np.ndarray
    agent: Agent
    world: World

    @property
    def graph(self) -> nx.DiGraph | None:
        return getattr(self.agent, "concept_graph", None)


def agent_rng_pair(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The world's and the agent's generators for ``seed``."""
    world_ss, agent_ss = np.random.SeedSequence(seed).spawn(2)
    return np.random.default_rng(world_ss), np.random.default_rng(agent_ss)


def run(
    scenario: Scenario,
    agent: str | Agent,
    *,
    mode: Mode | None = None,
    steps: int | None = None,
    seed: int | None = None,
    emit: EventSink | None = None,
    progress: Progress | None = None,
    prepare: Callable[[Agent], None] | None = None,
) -> RunResult:
    """Run ``agent`` (a registry name or a built agent) and return the scored result.

    ``prepare`` is called once after ``reset`` (e.g. to warm-start the agent's graph).
    """
    world = World(scenario, mode=mode)
    steps = scenario.steps if steps is None else steps
    seed = scenario.seed if seed is None else seed
    if isinstance(agent, str):
        name = agent
        params = agent_params(name, scenario.agents.get(name))
        agent = make_agent(name, params=params, rules=world.rules)
    world_rng, agent_rng = agent_rng_pair(seed)
    obs = world.reset(rng=world_rng)
    agent.reset(
        knowledge=world.knowledge(scenario.agents.get(agent.name)), rng=agent_rng, emit=emit
    )
    if prepare is not None:
        prepare(agent)
    tracker = LearnedAllTracker(world.rules) if hasattr(agent, "concept_graph") else None
    if tracker is not None:  # a warm start may hand it a complete graph: learned at step 0
        tracker.update(agent.concept_graph, agent.graph_revision, 0)  # type: ignore[attr-defined]
    pain = np.empty(steps, dtype=float)
    act, learn, step = agent.act, agent.learn, world.step
    start = time.perf_counter()
    for t in range(steps):
        action = act(obs)
        after = step(action)
        learn(obs, action, after)
        pain[t] = sum(after.pains)
        if tracker is not None:
            tracker.update(agent.concept_graph, agent.graph_revision, t)  # type: ignore[attr-defined]
        obs = after
        if progress is not None and (t + 1) % PROGRESS_EVERY == 0:
            progress(t + 1, steps)
    elapsed = time.perf_counter() - start
    if progress is not None:
        progress(steps, steps)
    record = score(
        scenario=scenario,
        agent=agent.name,
        mode=world.mode,
        seed=seed,
        pain=pain,
        learned_all_at=None if tracker is None else tracker.learned_all_at,
        graph=getattr(agent, "concept_graph", None),
        elapsed=elapsed,
    )
    return RunResult(record=record, pain=pain, agent=agent, world=world)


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
) -> dict[str, Any]:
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
