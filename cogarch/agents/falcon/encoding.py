"""Observation -> TD-FALCON input: complement-coded state, one-hot action, reward channel.

State: each resource's availability in the scenario's fixed resource order (0.0 where not yet
visible, as the observation gives it) followed by each primitive pain divided by its divisor
(``pain_scale``, :func:`cogarch.rl.pain_divisors`) and clipped to 1, then the complement of
all of them, (s, 1 - s). Actions are ids 0 .. |S| x |M| - 1, one-hot, never complement-coded;
invisible ones are masked, so the action space grows without a restart. The readings and the
reward are those every RL learner shares (:mod:`cogarch.rl`); the reward field holds values in
[0, 1], so the agent learns from the shared reward scaled by the pains' divisors and clipped
(:func:`cogarch.rl.bounded_reward`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cogarch.agents.falcon.fusion_art import complement
from cogarch.rl import readings
from cogarch.world import Observation

__all__ = ["reward_vector", "state_vector"]


def state_vector(obs: Observation, pain_max: Sequence[float] | None = None) -> np.ndarray:
    """Complement-coded state of an observation: 2 x (resources + pains) values in [0, 1].

    ``pain_max``: the pains' divisors (:func:`cogarch.rl.pain_divisors`; None: 1 each).
    """
    return complement(readings(obs, pain_max))


def reward_vector(q: float) -> np.ndarray:
    """Complement-coded reward channel input (q, 1 - q)."""
    return np.array([q, 1.0 - q])
