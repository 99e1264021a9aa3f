"""The world simulators and the contract every agent meets: observations and knowledge.

:class:`WorldProtocol` is what a world must do; :func:`open_world` picks the world of a scenario.
"""

from cogarch.world.core import Knowledge, Observation, Visibility, World
from cogarch.world.factory import open_world
from cogarch.world.protocol import WorldProtocol
from cogarch.world.rules import (
    Rule,
    RuleTable,
    RulesSealedError,
    Stage,
    compile_rules,
    sealed_rules,
)

__all__ = [
    "Knowledge",
    "Observation",
    "Rule",
    "RuleTable",
    "RulesSealedError",
    "Stage",
    "Visibility",
    "World",
    "WorldProtocol",
    "compile_rules",
    "open_world",
    "sealed_rules",
]
