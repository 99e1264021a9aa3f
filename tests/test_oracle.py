"""The oracle serves the strongest pain first: with two pains, each relieved by its own action,
it takes the action of whichever pain is larger, step after step."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.agents.oracle import OracleAgent
from cogarch.world import World
from ml_helpers import scenario

RULES = [
    {"sensor": "Food", "motor": "Eat", "relieves": "hunger"},
    {"sensor": "Well", "motor": "Drink", "relieves": "thirst"},
]


@pytest.mark.parametrize("hunger, thirst, served", [
    (0.6, 0.3, "Eat@Food"), (0.3, 0.6, "Drink@Well"), (0.25, 0.9, "Drink@Well"),
])
def test_of_two_pains_the_stronger_is_served_first(hunger: float, thirst: float,
                                                   served: str) -> None:
    sc = scenario(RULES, pains={"hunger": {"rate": 0.0, "threshold": 0.2, "initial": hunger},
                                "thirst": {"rate": 0.0, "threshold": 0.2, "initial": thirst}})
    world = World(sc)
    k = world.knowledge()
    agent = OracleAgent(rules=world.rules)
    agent.reset(knowledge=k, rng=np.random.default_rng(0))
    obs = world.reset(rng=np.random.default_rng(1))
    assert obs.pains[k.pains.index("hunger")] == hunger
    motor, _, sensor = served.partition("@")
    assert agent.act(obs) == k.action(k.sensors.index(sensor), k.motors.index(motor))
    # Relieved, the stronger pain drops below the other: the next step serves the other one.
    obs = world.step(agent.act(obs))
    other = "Eat@Food" if served == "Drink@Well" else "Drink@Well"
    motor, _, sensor = other.partition("@")
    assert agent.act(obs) == k.action(k.sensors.index(sensor), k.motors.index(motor))
