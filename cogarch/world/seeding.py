"""How a run is seeded: one ``SeedSequence(seed)`` spawned into the world's and the agent's rngs.

The runner and the Gymnasium environment both seed worlds here, so ``reset(seed=S)`` of the env
and ``cogarch run --seed S`` give the same world.
"""

from __future__ import annotations

import numpy as np


def world_and_agent_rngs(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The world's and the agent's generators for ``seed``."""
    world_ss, agent_ss = np.random.SeedSequence(seed).spawn(2)
    return np.random.default_rng(world_ss), np.random.default_rng(agent_ss)
