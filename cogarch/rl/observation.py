"""The flat observation vector: what the deep learners and the Gymnasium env see.

The vector (float32), field by field, in this order:

1. ``availability:R`` for each resource R in the scenario's resource order: f_R in (0, 1] once R is
   introduced, 0.0 before (graded worlds), exactly as :class:`~cogarch.world.Observation` gives it;
2. ``pain:P`` for each primitive pain P: its value after the step, in [0, max_P];
3. ``sensor:S`` for each sensor S: 1.0 if visible in the current stage, else 0.0;
4. ``motor:M`` for each motor M: 1.0 if visible, else 0.0.

Fields 1-2 are the readings TD-FALCON and the Q-learner see (section 5 of the reference; they
divide each pain by its cap, :func:`cogarch.rl.readings`); 3-4 make
the visible pairs, i.e. the action mask (every visible sensor with every visible motor), part of
the state. The rule table is never in it.

The vector is not clipped or normalised: pains run up to their caps, which the Gymnasium env's
observation space states (:meth:`ObservationLayout.bounds`). The reward next to it is the shared
one (:func:`cogarch.rl.reward`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cogarch.world import Knowledge, Observation, Visibility


@dataclass(frozen=True)
class ObservationLayout:
    """The flat observation of a world with the names and sizes in ``knowledge``."""

    knowledge: Knowledge
    _flags: dict[int, tuple[float, ...]] = field(default_factory=dict, repr=False, compare=False)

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
        """(low, high) of every field; pains are bounded by ``pain_max`` (infinite if None)."""
        k = self.knowledge
        low = np.zeros(self.size, dtype=np.float32)
        high = np.ones(self.size, dtype=np.float32)
        n_r = len(k.resources)
        tops = [np.inf] * len(k.pains) if pain_max is None else list(pain_max)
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
        values = obs.availability + obs.pains + self._visible_flags(obs.visible)
        return np.array(values, dtype=np.float32)


__all__ = ["ObservationLayout"]
