"""Observation -> TD-FALCON input: complement-coded state, one-hot action, reward in [0, 1].

State: each resource's availability in the scenario's fixed resource order (0.0 where not yet
visible, as the observation gives it) followed by each primitive pain clipped to [0, 1], then
the complement of all of them, (s, 1 - s). Actions are ids 0 .. |S| x |M| - 1, one-hot, never
complement-coded; invisible ones are masked, so the action space grows without a restart.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from cogarch.agents.falcon.fusion_art import complement
from cogarch.world import Observation


def state_vector(obs: Observation) -> np.ndarray:
    """Complement-coded state of an observation: 2 x (resources + pains) values in [0, 1]."""
    raw = np.clip(np.array(obs.availability + obs.pains, dtype=float), 0.0, 1.0)
    return complement(raw)


def reward(before: Observation, after: Observation, mode: Literal["level", "change"]) -> float:
    """r in [0, 1]: 1 - P_p after the step, or 0.5 + half the drop in P_p (``change``)."""
    if mode == "level":
        r = 1.0 - after.pain
    else:
        r = 0.5 + 0.5 * (before.pain - after.pain)
    return min(1.0, max(0.0, r))


def reward_vector(q: float) -> np.ndarray:
    """Complement-coded reward channel input (q, 1 - q)."""
    return np.array([q, 1.0 - q])
