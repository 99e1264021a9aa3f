"""The world simulator and the contract every agent meets: observations and knowledge."""

from cogarch.world.core import Knowledge, Observation, Visibility, World
from cogarch.world.rules import Rule, RuleTable, Stage, compile_rules

__all__ = [
    "Knowledge",
    "Observation",
    "Rule",
    "RuleTable",
    "Stage",
    "Visibility",
    "World",
    "compile_rules",
]
