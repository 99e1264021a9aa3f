"""The agent contract as checks CI runs, like Gymnasium's ``env_checker``.

:func:`check_agent` runs each named check on fresh agents built by ``make()``, driving them with
the runner's own loop (:func:`cogarch.run.loop.run_spec`), so what is checked is what every
command runs:

- :func:`check_action` - ``act`` returns an int action id that is visible (every step);
- :func:`check_determinism` - a seed gives the same actions, with or without an event sink;
- :func:`check_events` - the agent emits at most one event per step, and each event the runner
  passes on names the step and the action taken (agents need not emit at all);
- :func:`check_graph` - a concept graph, when the agent has one, follows the schema of
  :mod:`cogarch.concepts.graph` (the validator of :mod:`cogarch.graphio.schema`) and
  ``graph_revision`` is an int;
- :func:`check_checkpoint` - a run stopped part-way and continued from its checkpoint takes the
  same actions, emits the same events and ends with the same record and graph as an
  uninterrupted run (agents that set ``checkpoints = False`` or whose state cannot be pickled
  are skipped: ``--checkpoint`` refuses them, saying why).
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

import networkx as nx

from cogarch.agents.base import Agent, capabilities
from cogarch.run.callbacks import CheckAction
from cogarch.run.checkpoint import CheckpointError
from cogarch.errors import GraphFileError
from cogarch.events import StepEvent
from cogarch.graphio.schema import validate
from cogarch.graphio import json_io
from cogarch.run.record import TIMING_KEYS
from cogarch.run.checkpointing import Checkpoints
from cogarch.run.loop import RunResult, run_spec
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import Mode, Scenario
from cogarch.world import Knowledge, Observation

#: Builds a fresh agent for each episode.
MakeAgent = Callable[[], Agent]


class ContractError(AssertionError):
    """An agent broke the agent contract; the message says how."""


def check_action(t: int, obs: Observation, action: object) -> None:
    """``action`` (chosen at step ``t``) is an int action id visible in ``obs``."""
    if not isinstance(action, int) or isinstance(action, bool):
        raise ContractError(f"step {t}: act returned {action!r}, not an int action id")
    if not 0 <= action < len(obs.visible.mask) or not obs.visible.mask[action]:
        raise ContractError(f"step {t}: action {action} is not visible")


def episode(
    make: MakeAgent, spec: RunSpec, scenario: Scenario, *, events: list[StepEvent] | None
) -> tuple[list[int], RunResult]:
    """One run through the runner, :func:`check_action` on every step; its actions and result."""
    actions: list[int] = []

    def check(t: int, obs: Observation, action: object) -> None:
        check_action(t, obs, action)
        if isinstance(action, int):  # always, once checked
            actions.append(action)

    try:
        result = run_spec(
            spec,
            scenario=scenario,
            agent=make(),
            emit=None if events is None else events.append,
            callbacks=[CheckAction(check)],
        )
    except ValueError as exc:  # the runner's envelope: more than one event in a step
        raise ContractError(str(exc)) from None
    return actions, result


def check_determinism(first: list[int], second: list[int], *, seed: int) -> None:
    """Two runs with the same seed (one with an event sink) took the same actions."""
    if first != second:
        t = next(i for i, (a, b) in enumerate(zip(first, second)) if a != b)
        raise ContractError(
            f"not deterministic: runs with seed {seed} differ at step {t} "
            "(or emitting events changed the behaviour)"
        )


def check_events(events: list[StepEvent], actions: list[int], knowledge: Knowledge) -> None:
    """One event per step reached the sink, naming that step and the action taken."""
    if len(events) != len(actions):
        raise ContractError(f"{len(events)} events for {len(actions)} steps")
    for t, (ev, a) in enumerate(zip(events, actions)):
        if ev.step != t or ev.action != knowledge.label(a):
            raise ContractError(
                f"event {t} says step {ev.step} action {ev.action!r}, "
                f"but step {t} did {knowledge.label(a)!r}"
            )


def check_graph(graph: nx.DiGraph) -> None:
    """Raise ContractError if ``graph`` does not follow the concept-graph schema."""
    try:
        validate(graph, source="concept_graph")
    except GraphFileError as exc:
        raise ContractError(str(exc)) from None


def check_graph_agent(agent: Agent) -> None:
    """An agent with ``concept_graph`` keeps an int ``graph_revision`` and a valid graph."""
    graph = capabilities(agent).graph_of(agent)
    if graph is None:
        return
    if not isinstance(getattr(agent, "graph_revision", None), int):
        raise ContractError("an agent with concept_graph must have an int graph_revision")
    check_graph(graph)


def check_agent(
    make: MakeAgent,
    scenario: Scenario,
    *,
    mode: Mode | None = None,
    steps: int = 300,
    seed: int = 0,
) -> None:
    """Run every contract check; raise :class:`ContractError` on the first broken rule."""
    spec = RunSpec.of_built_agent(scenario, make().name, mode=mode, seed=seed, steps=steps)
    events: list[StepEvent] = []
    first, result = episode(make, spec, scenario, events=events)
    second, _ = episode(make, spec, scenario, events=None)
    check_determinism(first, second, seed=seed)
    check_events(events, first, result.world.knowledge())
    check_graph_agent(result.agent)
    check_checkpoint(make, spec, scenario, whole=(first, events, result), stop_at=steps * 2 // 3)


class _Stop(Exception):
    """Stops a run part-way, as a kill would."""


def _comparable(result: RunResult) -> tuple[dict, str | None]:
    record = {k: v for k, v in result.record.items() if k not in TIMING_KEYS}
    graph = result.graph
    return record, None if graph is None else json_io.dumps(graph)


def check_checkpoint(
    make: MakeAgent,
    spec: RunSpec,
    scenario: Scenario,
    *,
    whole: tuple[list[int], list[StepEvent], RunResult],
    stop_at: int,
) -> None:
    """A run stopped at ``stop_at`` and continued from its last checkpoint equals ``whole``."""
    if not capabilities(make()).checkpoints:
        return
    actions_whole, events_whole, result_whole = whole
    actions: list[int] = []
    events: list[StepEvent] = []
    stopping = [stop_at]

    def check(t: int, obs: Observation, action: object) -> None:
        check_action(t, obs, action)
        if t in stopping:  # once: the continued run goes on past it
            stopping.clear()
            raise _Stop
        actions.append(action)  # type: ignore[arg-type]

    every = max(1, stop_at // 2)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "checkpoint"
        try:
            run_spec(spec, scenario=scenario, agent=make(), emit=events.append,
                     callbacks=[CheckAction(check), Checkpoints.at(path, spec, every=every)])
        except _Stop:
            pass
        except CheckpointError:  # its state cannot be pickled: --checkpoint refuses it, says why
            return
        cont = Checkpoints.at(path, spec, every=every, resume=path)
        assert cont.resume is not None
        at = cont.resume.step
        del actions[at:], events[at:]  # what a kill loses: the steps after the checkpoint
        resumed = run_spec(spec, scenario=scenario, agent=make(), emit=events.append,
                           callbacks=[CheckAction(check), cont])
    if actions != actions_whole or [e.to_dict() for e in events] != [
        e.to_dict() for e in events_whole
    ]:
        t = next((i for i, (a, b) in enumerate(zip(actions, actions_whole)) if a != b), at)
        raise ContractError(
            f"checkpoint: a run continued from step {at} differs from the uninterrupted run "
            f"(actions or events, from step {t}); the agent's state is not all in the agent, "
            "or it depends on something a checkpoint does not restore"
        )
    if _comparable(resumed) != _comparable(result_whole):
        raise ContractError(
            f"checkpoint: a run continued from step {at} ends with another record or graph "
            "than the uninterrupted run"
        )
