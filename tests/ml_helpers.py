"""Helpers for the ML agent's tests: tiny worlds in code, forced steps, crafted observations."""

from __future__ import annotations

from typing import Any

import numpy as np

from cogarch.agents.ml import MLAgent, MLParams
from cogarch.events import StepEvent
from cogarch.run.envelope import Envelope
from cogarch.scenario.model import Scenario
from cogarch.world import Observation, World


def scenario(rules: list[dict[str, Any]], *, pains: dict[str, Any] | None = None,
             resources: dict[str, float] | None = None, sensors: list[str] | None = None,
             motors: list[str] | None = None, steps: int = 2_000, **extra: Any) -> Scenario:
    """A scenario from its rules; sensors, motors and resources default to the names used."""
    sensors = sensors or list(dict.fromkeys(r["sensor"] for r in rules))
    motors = motors or list(dict.fromkeys(r["motor"] for r in rules))
    if resources is None:
        names = [r.get(k) for r in rules for k in ("restores", "consumes")]
        resources = {n: 4.0 for n in dict.fromkeys(n for n in names if n)}
    data: dict[str, Any] = {
        "format": 1, "name": "t", "steps": steps, "sensors": sensors, "motors": motors,
        "pains": pains or {"hunger": {"rate": 0.05, "threshold": 0.2}},
        "resources": {n: {"tau": tau} for n, tau in resources.items()},
        "rules": rules,
    }
    data.update(extra)
    return Scenario.model_validate(data)


class Driver:
    """A world and an ML agent; ``do(label)`` forces an action and lets the agent learn."""

    def __init__(self, sc: Scenario, params: MLParams | None = None, *, seed: int = 0,
                 mode: str | None = None) -> None:
        self.world = World(sc, mode=mode)  # type: ignore[arg-type]
        self.k = self.world.knowledge()
        self.agent = MLAgent(params or MLParams())
        self.events: list[StepEvent] = []
        self.obs = self.world.reset(rng=np.random.default_rng(seed))
        self.envelope = Envelope(self.k, self.agent.name, self.events.append)
        self.agent.reset(knowledge=self.k, rng=np.random.default_rng(seed + 1),
                         emit=self.envelope.collect)

    def action(self, label: str) -> int:
        motor, _, sensor = label.partition("@")
        return self.k.action(self.k.sensors.index(sensor), self.k.motors.index(motor))

    def do(self, label: str) -> Observation:
        a = self.action(label)
        after = self.world.step(a)
        self.agent.learn(self.obs, a, after)
        self.envelope.send(self.obs, a, after)
        self.obs = after
        return after

    def step(self) -> StepEvent:
        """Let the agent choose one step; return its event."""
        a = self.agent.act(self.obs)
        after = self.world.step(a)
        self.agent.learn(self.obs, a, after)
        self.envelope.send(self.obs, a, after)
        self.obs = after
        return self.events[-1]

    def run(self, steps: int) -> list[StepEvent]:
        return [self.step() for _ in range(steps)]

    @property
    def graph(self):
        return self.agent.concept_graph

    def learned(self, kind: str) -> list[str]:
        return [x.subject for ev in self.events for x in ev.learned if x.kind == kind]


def chain(levels: int) -> list[dict[str, Any]]:
    """Rules of a small chain: Eat@Food, Buy@Shop, Work@Office, ...; the last consumes nothing."""
    names = [("Food", "Eat", "food"), ("Shop", "Buy", "money"), ("Office", "Work", "job"),
             ("Park", "Play", "mood"), ("Home", "Sleep", "energy")][:levels]
    rules: list[dict[str, Any]] = []
    for i, (s, m, r) in enumerate(names):
        rule: dict[str, Any] = {"sensor": s, "motor": m}
        if i == 0:
            rule["relieves"] = "hunger"
        else:
            rule["restores"] = names[i - 1][2]
            rule["amount"] = 2.0
        if i < levels - 1:
            rule["consumes"] = r
        rules.append(rule)
    return rules
