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
- ``world``: the world's own reward of the step, not derived from the pains: Crafter's (+1 for
  each achievement first unlocked in the episode, +-0.1 per health point gained or lost, summed
  over a macro's primitive steps); the resource worlds have none and give 0. Bounded (for
  TD-FALCON): 0.5 + r / 2 clipped to [0, 1].

A learner whose reward field is bounded (TD-FALCON's fusion-ART reward channel holds values in
[0, 1]) uses :func:`bounded_reward`: the same reward scaled by a bound B on P_p and clipped to
[0, 1]. B is the sum of the pains' divisors (:func:`cogarch.rl.pain_divisors`): with
``pain_scale: reach`` (default) each pain's ``max`` or 5 x its threshold, whichever is lower, a
pain a run reaches, so the reward spreads over [0, 1] in every world; with ``pain_scale: cap``
the sum of the caps (:attr:`~cogarch.world.Knowledge.pain_bound`), the scaling before issue 28,
under which the calibration grid's uncapped cells (``max`` 1001) gave rewards within 0.994-1.
Up to B the reward is an affine function of P_p; above it it is 0 (with the caps as the
bound, P_p never exceeds it and the clip changes nothing). In the shipped worlds (threshold 0.2,
cap 1) both bounds are 1 and it equals :func:`reward` to the bit.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from cogarch.world import Observation

RewardMode = Literal["level", "clipped", "change", "world"]

#: What each mode is, for parameter descriptions and ``--help``.
REWARD_HELP = (
    "level: 1 - P_p after the step (unclipped, an affine function of the score in every world); "
    "clipped: 1 - P_p clipped to [0, 1] (cogarch 0.1); change: 0.5 + half the drop of P_p; "
    "world: the world's own reward (Crafter's; 0 in the resource worlds, which have none)."
)


#: The reward field of a learner's parameters: ``reward: Reward = "level"``.
Reward = Annotated[RewardMode, Field(description=REWARD_HELP)]


def reward(before: Observation, after: Observation, mode: RewardMode = "level") -> float:
    """The shared reward of one transition (see the module docstring for the modes)."""
    if mode == "level":
        return 1.0 - after.pain
    if mode == "clipped":
        return min(1.0, max(0.0, 1.0 - after.pain))
    if mode == "world":
        return after.reward
    return 0.5 + 0.5 * (before.pain - after.pain)


def bounded_reward(
    before: Observation, after: Observation, mode: RewardMode, *, bound: float
) -> float:
    """The reward in [0, 1] for a learner that needs one: P_p scaled by ``bound``, clipped.

    ``level``: 1 - P_p / bound; ``change``: 0.5 + (P_before - P_after) / (2 bound); ``clipped``
    is already in [0, 1] and is returned unscaled (cogarch 0.1's signal). Each value is then
    clipped to [0, 1]: with the caps' sum as ``bound`` P_p never exceeds it, so the clip
    changes nothing there; with ``bound`` 1 (the shipped worlds) it is :func:`reward` to the bit.
    """
    if mode == "level":
        return max(0.0, 1.0 - after.pain / bound)
    if mode == "clipped":
        return min(1.0, max(0.0, 1.0 - after.pain))
    if mode == "world":
        return min(1.0, max(0.0, 0.5 + 0.5 * after.reward))
    return min(1.0, max(0.0, 0.5 + 0.5 * ((before.pain - after.pain) / bound)))


def scaled_reward(
    before: Observation, after: Observation, mode: RewardMode, *, bound: float
) -> float:
    """The shared reward with P_p over ``bound``, unclipped (the deep learners').

    ``level``: 1 - P_p / bound; ``change``: 0.5 + (P_before - P_after) / (2 bound); ``clipped``
    and ``world`` do not read P_p on a scale of their own and are :func:`reward` unchanged. A
    ``bound`` of 1 is :func:`reward` itself (no division, so no rounding either)."""
    if bound == 1.0 or mode in ("clipped", "world"):
        return reward(before, after, mode)
    if mode == "level":
        return 1.0 - after.pain / bound
    return 0.5 + 0.5 * ((before.pain - after.pain) / bound)


__all__ = ["REWARD_HELP", "RewardMode", "bounded_reward", "reward", "scaled_reward"]
