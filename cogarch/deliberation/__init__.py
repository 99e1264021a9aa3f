"""Deliberation: backward planning through a concept graph (no motivation here)."""

from cogarch.deliberation.planner import Plan, plan_backward, plan_target

__all__ = ["Plan", "plan_backward", "plan_target"]
