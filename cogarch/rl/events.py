"""The step event of a reinforcement learner: what it alone knows of its step.

The decision (explore/exploit), the top Q values, the TD error, epsilon and the reward (in
``extra``); the runner adds the envelope (step, agent, action, outcome).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from cogarch.events import Learned, Reason, StepEvent
from cogarch.world import Knowledge


def top_candidates(
    knowledge: Knowledge, actions: np.ndarray, q: np.ndarray, n: int
) -> tuple[tuple[str, float], ...]:
    """The ``n`` best visible actions with their values, best first (stable among ties)."""
    top = np.argsort(-q, kind="stable")[:n]
    return tuple((knowledge.label(int(actions[i])), float(q[i])) for i in top)


def rl_event(
    *,
    reason: Reason,
    q_values: tuple[tuple[str, float], ...],
    td_error: float,
    epsilon: float,
    reward: float,
    learned: tuple[Learned, ...] = (),
    categories: int | None = None,
    extra: Mapping[str, Any] | None = None,
) -> StepEvent:
    """What an RL learner alone knows of its step: the decision, values, TD error; epsilon and
    the reward in ``extra``. The runner fills the envelope (step, agent, action, outcome)."""
    return StepEvent(
        reason=reason,
        learned=learned,
        q_values=q_values,
        td_error=float(td_error),
        categories=categories,
        extra={**(extra or {}), "epsilon": epsilon, "reward": reward},
    )


__all__ = ["rl_event", "top_candidates"]
