"""Shared fixtures: tiny hand-made scenarios built in code."""

from __future__ import annotations

from typing import Any

import pytest

from cogarch.scenario.model import Scenario


def make_scenario(**overrides: Any) -> Scenario:
    """A two-level world: Eat@Food relieves hunger using food; Buy@Shop restores food."""
    data: dict[str, Any] = {
        "format": 1,
        "name": "tiny",
        "steps": 100,
        "sensors": ["Food", "Shop"],
        "motors": ["Eat", "Buy"],
        "pains": {"hunger": {"rate": 0.1, "threshold": 0.2}},
        "resources": {"food": {"tau": 2.0}},
        "rules": [
            {"sensor": "Food", "motor": "Eat", "relieves": "hunger", "consumes": "food"},
            {"sensor": "Shop", "motor": "Buy", "restores": "food"},
        ],
    }
    data.update(overrides)
    return Scenario.model_validate(data)


@pytest.fixture
def tiny() -> Scenario:
    return make_scenario()
