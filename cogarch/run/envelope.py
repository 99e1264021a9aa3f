"""The event envelope: each step's event gets the step, agent, action and outcome the runner
knows, whatever the agent emitted."""

from __future__ import annotations

from dataclasses import replace

from cogarch.concepts.graph import pain_id
from cogarch.events import EventSink, PainReading, StepEvent, describe_outcome, stored_why
from cogarch.world import Knowledge, Observation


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
                extra_steps=max(0, after.step - before.step - 1),
                agent=self._agent,
                action=k.label(action),
                outcome=describe_outcome(k, after),
            )
        )
