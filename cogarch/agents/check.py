"""The agent contract as something CI runs (like Gymnasium's env checker).

``check_agent(make, scenario)`` builds fresh agents with ``make()`` and checks: actions are
visible action ids; a run is deterministic for a seed; with an event sink exactly one
:class:`~cogarch.events.StepEvent` per step is emitted, naming the action taken; a concept
graph, when the agent has one, follows the schema of :mod:`cogarch.concepts.graph`.
"""

from __future__ import annotations

from collections.abc import Callable

import networkx as nx

from cogarch.agents.base import Agent
from cogarch.concepts import EDGE_KINDS, FORMAT_NAME, NODE_KINDS
from cogarch.events import StepEvent
from cogarch.runner import agent_rng_pair
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import World


class ContractError(AssertionError):
    """An agent broke the agent contract; the message says how."""


def _episode(
    make: Callable[[], Agent], scenario: Scenario, *, mode: Mode | None, steps: int, seed: int,
    sink: list[StepEvent] | None,
) -> tuple[list[int], Agent]:
    world = World(scenario, mode=mode)
    world_rng, agent_rng = agent_rng_pair(seed)
    obs = world.reset(rng=world_rng)
    agent = make()
    agent.reset(knowledge=world.knowledge(), rng=agent_rng,
                emit=None if sink is None else sink.append)
    actions = []
    for t in range(steps):
        a = agent.act(obs)
        if not isinstance(a, int) or isinstance(a, bool):
            raise ContractError(f"step {t}: act returned {a!r}, not an int action id")
        if not obs.visible.mask[a]:
            raise ContractError(f"step {t}: action {a} ({world.rules.label(a)}) is not visible")
        after = world.step(a)
        agent.learn(obs, a, after)
        if sink is not None and len(sink) != t + 1:
            raise ContractError(f"step {t}: {len(sink)} events emitted, expected {t + 1}")
        actions.append(a)
        obs = after
    return actions, agent


def check_graph(graph: nx.DiGraph) -> None:
    """Raise ContractError if ``graph`` does not follow the concept-graph schema."""
    if graph.graph.get("format") != FORMAT_NAME:
        raise ContractError(f"graph attribute format is {graph.graph.get('format')!r}")
    for node, data in graph.nodes(data=True):
        if data.get("kind") not in NODE_KINDS:
            raise ContractError(f"node {node!r} has kind {data.get('kind')!r}")
    for u, v, data in graph.edges(data=True):
        if data.get("kind") not in EDGE_KINDS:
            raise ContractError(f"edge {u} -> {v} has kind {data.get('kind')!r}")
        w = data.get("weight")
        if not isinstance(w, float | int) or not 0.0 <= w <= 1.0:
            raise ContractError(f"edge {u} -> {v} has weight {w!r}, not in [0, 1]")


def check_agent(
    make: Callable[[], Agent], scenario: Scenario, *, mode: Mode | None = None,
    steps: int = 300, seed: int = 0,
) -> None:
    """Run the contract checks; raise :class:`ContractError` on the first broken rule."""
    events: list[StepEvent] = []
    first, agent = _episode(make, scenario, mode=mode, steps=steps, seed=seed, sink=events)
    second, _ = _episode(make, scenario, mode=mode, steps=steps, seed=seed, sink=None)
    if first != second:
        t = next(i for i, (a, b) in enumerate(zip(first, second)) if a != b)
        raise ContractError(f"not deterministic: runs with seed {seed} differ at step {t} "
                            "(or emitting events changed the behaviour)")
    knowledge = World(scenario, mode=mode).knowledge()
    for t, (ev, a) in enumerate(zip(events, first)):
        if ev.step != t or ev.action != knowledge.label(a):
            raise ContractError(f"event {t} says step {ev.step} action {ev.action!r}, "
                                f"but step {t} did {knowledge.label(a)!r}")
    graph = getattr(agent, "concept_graph", None)
    if graph is not None:
        if not isinstance(getattr(agent, "graph_revision", None), int):
            raise ContractError("an agent with concept_graph must have an int graph_revision")
        check_graph(graph)
