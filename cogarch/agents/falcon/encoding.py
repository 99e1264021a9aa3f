"""Observation -> TD-FALCON input: complement-coded state, one-hot action, reward channel.

State: each resource's availability in the scenario's fixed resource order (0.0 where not yet
visible, as the observation gives it) followed by each primitive pain clipped to [0, 1], then
the complement of all of them, (s, 1 - s). Actions are ids 0 .. |S| x |M| - 1, one-hot, never
complement-coded; invisible ones are masked, so the action space grows without a restart.
The readings and the reward are those every RL learner shares
(:mod:`cogarch.agents.reinforcement`).
"""

from __future__ import annotations

import numpy as np

from cogarch.agents.falcon.fusion_art import complement
from cogarch.agents.reinforcement import readings, reward

__all__ = ["reward", "reward_vector", "state_vector"]  # reward: the shared one, re-exported
from cogarch.world import Observation


def state_vector(obs: Observation) -> np.ndarray:
    """Complement-coded state of an observation: 2 x (resources + pains) values in [0, 1]."""
    return complement(readings(obs))


def reward_vector(q: float) -> np.ndarray:
    """Complement-coded reward channel input (q, 1 - q)."""
    return np.array([q, 1.0 - q])
