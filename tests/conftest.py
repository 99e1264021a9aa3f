"""Shared fixtures: tiny hand-made scenarios built in code."""

from __future__ import annotations

import os
from collections.abc import Iterator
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


@pytest.fixture(autouse=True, scope="session")
def _checkpoint_key(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Checkpoints signed with a key of the test session's, not the user's own."""
    old = os.environ.get("COGARCH_CHECKPOINT_KEY")
    os.environ["COGARCH_CHECKPOINT_KEY"] = str(tmp_path_factory.mktemp("key") / "checkpoint.key")
    yield
    if old is None:
        os.environ.pop("COGARCH_CHECKPOINT_KEY", None)
    else:
        os.environ["COGARCH_CHECKPOINT_KEY"] = old
