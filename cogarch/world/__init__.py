"""The world simulator and the contract every agent meets: observations and knowledge."""

from cogarch.world.core import Knowledge, Observation, Visibility, World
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
    "compile_rules",
    "sealed_rules",
]
