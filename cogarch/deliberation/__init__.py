"""Deliberation: backward planning through a concept graph (no motivation here).

:func:`plan_backward` plans on a networkx graph (the oracle, tests, tools); :class:`GoalIndex`
applies the same rule to integer indices for agents that plan every step.
"""

from cogarch.deliberation.index import GoalIndex
from cogarch.deliberation.planner import Plan, plan_backward, plan_target

__all__ = ["GoalIndex", "Plan", "plan_backward", "plan_target"]
