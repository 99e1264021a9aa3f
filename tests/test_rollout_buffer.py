"""PPO's mask-table rollout buffer yields what sb3-contrib's buffer yields, in far less memory."""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.rl  # every test here needs the rl extra

pytest.importorskip("torch")
pytest.importorskip("sb3_contrib")

import torch  # noqa: E402
from gymnasium import spaces  # noqa: E402
from sb3_contrib.common.maskable.buffers import MaskableRolloutBuffer  # noqa: E402

from cogarch.agents.deep.rollout import MaskTableRolloutBuffer  # noqa: E402

N_STEPS, N_ACTIONS, OBS = 24, 9, 3


def masks() -> list[np.ndarray | None]:
    """Stage-like masks: runs of one mask, a change, a return to an earlier one, and None."""
    a = np.array([True] * 4 + [False] * 5)
    b = np.array([True] * 6 + [False] * 3)
    return [a] * 8 + [b] * 8 + [a] * 4 + [None] * 4


def filled(cls: type[MaskableRolloutBuffer]) -> MaskableRolloutBuffer:
    space = spaces.Box(low=0.0, high=1.0, shape=(OBS,), dtype=np.float32)
    buf = cls(N_STEPS, space, spaces.Discrete(N_ACTIONS), "cpu", gae_lambda=0.95, gamma=0.99)
    rng = np.random.default_rng(7)
    for step, mask in enumerate(masks()):
        buf.add(
            rng.random((1, OBS), dtype=np.float32),
            np.array([[step % N_ACTIONS]]),
            np.array([rng.random()]),
            np.array([step == 0]),
            torch.tensor([[rng.random()]]),
            torch.tensor([rng.random()]),
            action_masks=None if mask is None else mask[None].copy(),
        )
    buf.compute_returns_and_advantage(last_values=torch.tensor([[0.5]]), dones=np.array([False]))
    return buf


def samples(buf: MaskableRolloutBuffer) -> list:
    np.random.seed(3)  # get() permutes with numpy's global generator
    return list(buf.get(batch_size=5))


def test_minibatches_equal_sb3_contribs_with_masks_as_booleans():
    ours, theirs = samples(filled(MaskTableRolloutBuffer)), samples(filled(MaskableRolloutBuffer))
    assert len(ours) == len(theirs) == 5
    for mine, ref in zip(ours, theirs, strict=True):
        for field in ("observations", "actions", "old_values", "old_log_prob", "advantages",
                      "returns"):
            assert torch.equal(getattr(mine, field), getattr(ref, field)), field
        assert mine.action_masks.dtype == torch.bool
        assert torch.equal(mine.action_masks, ref.action_masks.bool())


def test_each_run_of_one_mask_is_stored_once():
    buf = filled(MaskTableRolloutBuffer)
    # a, b, a again, then all-True: four rows for 24 steps
    assert len(buf.mask_table) == 4
    assert buf.action_masks.shape == (N_STEPS, 1)
    buf.reset()
    assert buf.mask_table == [] and not buf.full


def test_refuses_non_discrete_actions():
    space = spaces.Box(low=0.0, high=1.0, shape=(OBS,), dtype=np.float32)
    with pytest.raises(ValueError, match="Discrete"):
        MaskTableRolloutBuffer(4, space, spaces.MultiDiscrete([2, 3]), "cpu")
