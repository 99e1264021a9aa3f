"""PPO's rollout buffer with each distinct action mask stored once, not one float32 row per step.

sb3-contrib's ``MaskableRolloutBuffer`` keeps a float32 mask row for every step of a rollout:
``n_steps x n_actions x 4`` bytes, 8 GB for 2,048 steps at a million actions (the 1,000-level
chain). A world's mask changes only when its stage does, so this buffer keeps a table of the
distinct masks (booleans) and one row index per step. The minibatches it yields hold the same
masks, as booleans; sb3-contrib turns masks into booleans before using them
(``MaskableCategorical.apply_masking``), so training sees exactly the same numbers.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from sb3_contrib.common.maskable.buffers import (
    MaskableRolloutBuffer,
    MaskableRolloutBufferSamples,
)
from stable_baselines3.common.buffers import RolloutBuffer


class MaskTableRolloutBuffer(MaskableRolloutBuffer):
    """A ``MaskableRolloutBuffer`` (Discrete actions) whose masks are a table of distinct rows.

    ``action_masks`` holds, per step and environment, an index into ``mask_table``; ``get`` then
    flattens it as it flattens the other per-step arrays.
    """

    mask_table: list[np.ndarray]

    def reset(self) -> None:
        # Not MaskableRolloutBuffer.reset: that allocates the full float32 mask array.
        if not isinstance(self.action_space, spaces.Discrete):
            raise ValueError(f"MaskTableRolloutBuffer needs Discrete actions: {self.action_space}")
        self.mask_dims = int(self.action_space.n)
        self.mask_table = []
        self.action_masks = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        RolloutBuffer.reset(self)

    def add(self, *args: Any, action_masks: np.ndarray | None = None, **kwargs: Any) -> None:
        """Store the step's masks (all True when None, as the parent does) as table indices."""
        rows = (
            np.ones((self.n_envs, self.mask_dims), dtype=bool)
            if action_masks is None
            else np.asarray(action_masks, dtype=bool).reshape((self.n_envs, self.mask_dims))
        )
        for env, row in enumerate(rows):
            # A stage's mask repeats for many steps in a row, so comparing with the last entry
            # keeps the table at about one row per stage seen in the rollout.
            if not self.mask_table or not np.array_equal(self.mask_table[-1], row):
                self.mask_table.append(row.copy())
            self.action_masks[self.pos, env] = len(self.mask_table) - 1
        RolloutBuffer.add(self, *args, **kwargs)

    def _get_samples(  # type: ignore[override,unused-ignore]  # override only with sb3-contrib
        self, batch_inds: np.ndarray, env: Any = None
    ) -> MaskableRolloutBufferSamples:
        masks = np.stack([self.mask_table[i] for i in self.action_masks[batch_inds].ravel()])
        # The fields of MaskableRolloutBuffer._get_samples; not RolloutBuffer's, which would cast
        # the actions to float32.
        data = (
            self.observations[batch_inds],
            self.actions[batch_inds],
            self.values[batch_inds].flatten(),
            self.log_probs[batch_inds].flatten(),
            self.advantages[batch_inds].flatten(),
            self.returns[batch_inds].flatten(),
            masks,
        )
        return MaskableRolloutBufferSamples(*map(self.to_torch, data))
