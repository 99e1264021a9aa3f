"""The flat observation vector: what the deep learners and the Gymnasium env see.

The vector (float32), field by field, in this order:

1. ``availability:R`` for each resource R in the scenario's resource order: f_R in (0, 1] once R is
   introduced, 0.0 before (graded worlds), exactly as :class:`~cogarch.world.Observation` gives it;
2. ``pain:P`` for each primitive pain P: its value after the step over its divisor
   (``pain_divisors``, the learner's ``pain_scale``, :func:`cogarch.rl.pain_divisors`), not
   clipped; with no divisors (the Gymnasium env) the value itself, in [0, max_P];
3. ``sensor:S`` for each sensor S: 1.0 if visible in the current stage, else 0.0;
4. ``motor:M`` for each motor M: 1.0 if visible, else 0.0.

Fields 1-2 are the readings TD-FALCON and the Q-learner see (section 5 of the reference; they
divide each pain by its divisor and clip it to 1, :func:`cogarch.rl.readings`); the deep
learners' network needs no bins, so their pains are divided but not clipped: a pain far above
what a run reaches still reads larger. Where every divisor is 1 (the shipped worlds) the vector
is the values themselves, bit for bit. 3-4 make
the visible pairs, i.e. the action mask (every visible sensor with every visible motor), part of
the state. The rule table is never in it.

The vector is not clipped: pains run up to their caps over their divisors, which the Gymnasium
env's observation space states (:meth:`ObservationLayout.bounds`). The reward next to it is the
shared one (:func:`cogarch.rl.reward`; the deep learners scale its pain the same way,
:func:`cogarch.rl.scaled_reward`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cogarch.rl.state import DeepPainScale, pain_divisors, reward_bound
from cogarch.world import Knowledge, Observation, Visibility


@dataclass(frozen=True)
class ObservationLayout:
    """The flat observation of a world with the names and sizes in ``knowledge``."""

    knowledge: Knowledge
    #: Each pain's divisor (None: 1 each, the pains as the world gives them).
    pain_divisors: tuple[float, ...] | None = None
    _flags: dict[int, tuple[float, ...]] = field(default_factory=dict, repr=False, compare=False)
    _scale: tuple[float, ...] | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        d = self.pain_divisors  # None where every divisor is 1: nothing to divide
        object.__setattr__(self, "_scale", None if d is None or all(v == 1.0 for v in d) else d)

    @property
    def names(self) -> tuple[str, ...]:
        """One name per field, e.g. ``availability:food``, ``pain:hunger``, ``sensor:Food``."""
        k = self.knowledge
        return (
            tuple(f"availability:{r}" for r in k.resources)
            + tuple(f"pain:{p}" for p in k.pains)
            + tuple(f"sensor:{s}" for s in k.sensors)
            + tuple(f"motor:{m}" for m in k.motors)
        )

    @property
    def size(self) -> int:
        k = self.knowledge
        return len(k.resources) + len(k.pains) + len(k.sensors) + len(k.motors)

    def bounds(self, pain_max: Sequence[float] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of every field; pains are bounded by ``pain_max`` over their divisors
        (infinite if None)."""
        k = self.knowledge
        low = np.zeros(self.size, dtype=np.float32)
        high = np.ones(self.size, dtype=np.float32)
        n_r = len(k.resources)
        d = self._scale or (1.0,) * len(k.pains)
        tops = ([np.inf] * len(k.pains) if pain_max is None
                else [m / c for m, c in zip(pain_max, d, strict=True)])
        high[n_r : n_r + len(k.pains)] = tops
        return low, high

    def _visible_flags(self, vis: Visibility) -> tuple[float, ...]:
        flags = self._flags.get(vis.stage)
        if flags is None:
            k = self.knowledge
            flags = tuple(1.0 if i in vis.sensors else 0.0 for i in range(len(k.sensors)))
            flags += tuple(1.0 if i in vis.motors else 0.0 for i in range(len(k.motors)))
            self._flags[vis.stage] = flags
        return flags

    def encode(self, obs: Observation) -> np.ndarray:
        """The observation as a new float32 vector of :attr:`size` fields."""
        d = self._scale
        pains = obs.pains if d is None else tuple(
            v / c for v, c in zip(obs.pains, d, strict=True))
        values = obs.availability + pains + self._visible_flags(obs.visible)
        return np.array(values, dtype=np.float32)


def deep_reading(
    knowledge: Knowledge, pain_scale: DeepPainScale
) -> tuple[ObservationLayout, float]:
    """The layout (each pain over its divisor under ``pain_scale``) and the reward's bound
    (:func:`cogarch.rl.scaled_reward`) a deep learner reads a world with; the Gymnasium env
    reads it through this same function, so SB3 on the env sees what DQN and PPO see."""
    divisors = pain_divisors(knowledge, pain_scale)
    return ObservationLayout(knowledge, pain_divisors=divisors), reward_bound(divisors)


__all__ = ["ObservationLayout", "deep_reading"]
