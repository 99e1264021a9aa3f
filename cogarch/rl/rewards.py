"""The reward every reinforcement learner in cogarch learns from, defined once.

The paper scores an agent by its primitive pain P_p, the sum of the primitive pains after each
step, and the tables report its mean. The shared reward is an exact decreasing affine function of
that score in every world:

- ``level`` (default): r = 1 - P_p after the step, not clipped. Over any span of T steps the
  undiscounted return is T minus the span's summed P_p, T (1 - mean P_p), so a higher return over
  a span (the whole run, its tail) is exactly a lower mean pain over it, whatever the pains' caps:
  with two pains of ``max`` 1, P_p reaches 2 and r reaches -1. The learners maximise a discounted
  return, so the signal ranks policies as the score does; it does not make a learner optimal.
- ``clipped``: r = 1 - P_p clipped to [0, 1], cogarch 0.1's reward, kept for its presets
  (``q@cogarch-0.1``, ``falcon@cogarch-0.1``). Wherever P_p may exceed 1 it is 0 for every such
  step, so the learner is blind there; in the paper's chains (one pain, ``max`` 1) it equals
  ``level`` to the bit.
- ``change``: r = 0.5 + (P_before - P_after) / 2, the drop of pain. Its sum telescopes to the first
  minus the last pain, so it does not rank policies by mean pain (kept as an option).

A learner whose reward field is bounded (TD-FALCON's fusion-ART reward channel holds values in
[0, 1]) uses :func:`bounded_reward`: the same reward scaled by the world's own bound, the sum of
the pains' ``max`` (:attr:`~cogarch.world.Knowledge.pain_bound`), so it too is an affine function
of P_p, in [0, 1], and equal to :func:`reward` in the paper's chains (bound 1).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from cogarch.world import Observation

RewardMode = Literal["level", "clipped", "change"]

#: What each mode is, for parameter descriptions and ``--help``.
REWARD_HELP = (
    "level: 1 - P_p after the step (unclipped, an affine function of the score in every world); "
    "clipped: 1 - P_p clipped to [0, 1] (cogarch 0.1); change: 0.5 + half the drop of P_p."
)


#: The reward field of a learner's parameters: ``reward: Reward = "level"``.
Reward = Annotated[RewardMode, Field(description=REWARD_HELP)]


def reward(before: Observation, after: Observation, mode: RewardMode = "level") -> float:
    """The shared reward of one transition (see the module docstring for the modes)."""
    if mode == "level":
        return 1.0 - after.pain
    if mode == "clipped":
        return min(1.0, max(0.0, 1.0 - after.pain))
    return 0.5 + 0.5 * (before.pain - after.pain)


def bounded_reward(
    before: Observation, after: Observation, mode: RewardMode, *, bound: float
) -> float:
    """The reward in [0, 1] for a learner that needs one: P_p scaled by the world's ``bound``.

    ``level``: 1 - P_p / bound; ``change``: 0.5 + (P_before - P_after) / (2 bound); ``clipped``
    is already in [0, 1] and is returned unscaled (cogarch 0.1's signal). Each pain is capped at
    its ``max`` and ``bound`` is the sum of the caps, so P_p <= bound and the value stays in
    [0, 1]; with ``bound`` 1 (the paper's chains) it is :func:`reward` to the bit.
    """
    if mode == "level":
        return 1.0 - after.pain / bound
    if mode == "clipped":
        return min(1.0, max(0.0, 1.0 - after.pain))
    return 0.5 + 0.5 * ((before.pain - after.pain) / bound)


__all__ = ["REWARD_HELP", "RewardMode", "bounded_reward", "reward"]
