"""What a reinforcement learner reads of an observation, and the tabular learners' state.

- **Readings** (:func:`readings`): the availabilities in the scenario's resource order (0.0 where
  a resource is not visible yet, each in [0, 1]) then each primitive pain divided by its
  *divisor* (:func:`pain_divisors`) and clipped to 1. TD-FALCON's state field complement-codes
  them.
- **Pain scale** (:data:`PainScale`, each learner's ``pain_scale``): what a pain is divided by.

  - ``reach`` (default): ``min(max, REACH x threshold)``, :data:`REACH` = 5, the pain at five
    times its threshold, which a run reaches (a pain left unrelieved for ``4 x threshold /
    rate`` steps after crossing its threshold). In the shipped worlds (threshold 0.2, cap 1) it
    *is* the cap, so readings, keys and rewards there are those of ``cap`` bit for bit; in a
    world whose cap cannot be reached (the calibration grid's uncapped cells, ``max`` 1001) the
    pain still spreads over the bins the way it does in the shipped worlds, relative to its
    threshold, instead of sitting in bin 0 below 1001 / bins. A pain above it reads 1.
  - ``cap``: the pain's ``max``, the scaling before issue 28: a pain in [0, max] reads [0, 1]
    whether or not the run can get near ``max``.
  - ``raw`` (the deep learners' old scaling, :data:`DeepPainScale`): divisor 1, the pain as the
    world gives it. DQN and PPO read the pains unscaled before issue 28 (not over their caps),
    so ``raw``, not ``cap``, is the name that keeps their old inputs and rewards.
- **State encodings** (:class:`StateEncoding`): how ``q`` and ``dyna`` turn the readings into a
  table key, a named choice their parameters declare (so a tuner can search it):

  - ``bins``: equal-width bins per reading over [0, 1]; bin i holds [i / bins, (i + 1) / bins),
    a reading of exactly 1 falls in the last bin;
  - ``readings``: which readings make the state: ``all`` (default: availabilities and pains),
    ``pains`` (the pains only: the state a learner of the pains alone sees) or ``availability``
    (the availabilities only);
  - ``pain_bins``: the pains' own number of bins (default: ``bins``), so availabilities can be
    read coarsely and pains finely, or the other way round.

  The key is the int16 bin indices' bytes. The default (5 bins, ``all``) is cogarch's encoding
  since 0.1; in the paper's chains (one pain, ``max`` 1) it is the same key as before pains were
  normalised, bit for bit.
"""

from __future__ import annotations

from array import array
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from cogarch.world import Knowledge, Observation

StateReadings = Literal["all", "pains", "availability"]
PainScale = Literal["reach", "cap"]
#: The deep learners' choice: ``reach`` as above, or ``raw`` (their inputs before issue 28).
DeepPainScale = Literal["reach", "raw"]
#: ``reach``'s divisor is this many times a pain's threshold (or its cap, if lower): the cap over
#: the threshold of the shipped worlds (1 / 0.2), so those worlds read their pains as before.
REACH = 5.0

#: The parameter fields of a tabular state encoding, defined once (see :mod:`cogarch.rl.explore`
#: for why these are annotated types, not a base class).
Bins = Annotated[
    int, Field(ge=1, le=1000, description="Bins per reading (each reading in [0, 1]).")
]
PainBins = Annotated[
    int | None,
    Field(ge=1, le=1000, description="Bins per pain reading; default: bins."),
]
Readings = Annotated[
    StateReadings,
    Field(
        description="Readings in the state: all (availabilities and pains / max), pains, or "
        "availability."
    ),
]
#: The other fields q and dyna share, defined once here for both (annotated types, as above,
#: so each keeps its fields in its own order: ``discount: Discount = 0.9``,
#: ``top_q: TopQ = 5``).
Discount = Annotated[float, Field(ge=0.0, lt=1.0, description="Discount gamma.")]
TopQ = Annotated[int, Field(ge=1, le=50, description="Candidates listed in trace events.")]


PainScaleField = Annotated[
    PainScale,
    Field(
        description="What a pain reading is divided by: reach (its max or 5 x its threshold, "
        "whichever is lower: a pain a run reaches) or cap (its max, cogarch before issue 28)."
    ),
]

DeepPainScaleField = Annotated[
    DeepPainScale,
    Field(
        description="What a pain input and the reward's pain are divided by: reach (its max or "
        "5 x its threshold, whichever is lower: a pain a run reaches) or raw (1: the pain "
        "unscaled, DQN and PPO before issue 28)."
    ),
]


def pain_divisors(
    knowledge: Knowledge, scale: PainScale | DeepPainScale = "reach"
) -> tuple[float, ...]:
    """What each pain reading is divided by under ``scale`` (see the module docstring).

    A pain of threshold 0 has no threshold to scale by: its divisor is its cap."""
    if scale == "cap":
        return tuple(knowledge.pain_max)
    if scale == "raw":
        return tuple(1.0 for _ in knowledge.pain_max)
    return tuple(min(m, REACH * t) if t > 0 else m
                 for m, t in zip(knowledge.pain_max, knowledge.pain_thresholds, strict=True))


def reward_bound(divisors: Sequence[float]) -> float:
    """What P_p is divided by in a scaled reward (:func:`cogarch.rl.scaled_reward`): the mean of
    the pains' divisors (1 where there are none, and in the shipped worlds)."""
    return sum(divisors) / len(divisors) if divisors else 1.0


def _scale(pain_max: Sequence[float] | None) -> np.ndarray | None:
    """The divisors of the pain readings, or None where every cap is 1 (nothing to divide)."""
    if pain_max is None or all(m == 1.0 for m in pain_max):
        return None
    return np.array(pain_max, dtype=float)


def readings(obs: Observation, pain_max: Sequence[float] | None = None) -> np.ndarray:
    """Availabilities then primitive pains of ``obs``, each pain over its divisor and clipped
    to 1 (float64, [0, 1]).

    ``pain_max`` is the pains' divisors (:func:`pain_divisors`); None means 1 each. With the
    caps as divisors no pain exceeds its divisor, so the clip changes nothing there.
    """
    x = np.array(obs.availability + obs.pains, dtype=float)
    n_r = len(obs.availability)
    scale = _scale(pain_max)
    x[n_r:] = np.minimum(x[n_r:] if scale is None else x[n_r:] / scale, 1.0)
    return x


@dataclass(frozen=True)
class StateEncoding:
    """A tabular learner's state: which readings, binned how (see the module docstring)."""

    bins: int = 5
    readings: StateReadings = "all"
    pain_max: tuple[float, ...] | None = None  # the pains' divisors (their caps by default)
    pain_bins: int | None = None
    _scale: np.ndarray | None = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_scale", _scale(self.pain_max))

    @classmethod
    def of(
        cls,
        knowledge: Knowledge,
        *,
        bins: int,
        readings: StateReadings = "all",
        pain_bins: int | None = None,
        pain_scale: PainScale = "reach",
    ) -> StateEncoding:
        """The encoding of a world with ``knowledge``'s pains, each read over its divisor under
        ``pain_scale`` (:func:`pain_divisors`)."""
        return cls(
            bins=bins, readings=readings, pain_max=pain_divisors(knowledge, pain_scale),
            pain_bins=pain_bins,
        )

    @property
    def scale(self) -> np.ndarray | None:
        """The divisors of the pain readings, or None where every one is 1."""
        return self._scale

    @property
    def pain_bins_used(self) -> int:
        """The pains' number of bins: ``pain_bins``, else ``bins``."""
        return self.bins if self.pain_bins is None else self.pain_bins

    def pain_readings(self, pains: Sequence[float]) -> Sequence[float]:
        """The pains over their caps (the pains themselves where every cap is 1)."""
        if self._scale is None:
            return pains
        return [v / c for v, c in zip(pains, self._scale.tolist(), strict=True)]

    def key(self, obs: Observation) -> bytes:
        """The discretised state of ``obs`` as bytes (the int16 bin index of each reading):
        the availabilities' part, then the pains' (each reading is binned on its own)."""
        key = b""
        if self.readings != "pains":
            key = bin_readings(obs.availability, self.bins)
        if self.readings != "availability" and obs.pains:
            key += bin_readings(self.pain_readings(obs.pains), self.pain_bins_used)
        return key


def bin_readings(values: Sequence[float], bins: int) -> bytes:
    """``values`` (readings in [0, 1]) as int16 bin indices' bytes, native byte order: bin i
    holds [i / bins, (i + 1) / bins), 1 falls in the last bin. The one binning of the tabular
    learners; up to 16 values in plain Python with numpy's operations (float product, clip to
    [0, bins - 1], truncation to int16), more with numpy: the same bytes either way."""
    if len(values) <= 16:
        top = bins - 1
        return array("h", [int(min(max(v * bins, 0.0), top)) for v in values]).tobytes()
    x = np.array(values, dtype=float)
    x *= bins
    return np.minimum(np.maximum(x, 0.0), bins - 1).astype(np.int16).tobytes()


def state_key(
    obs: Observation,
    *,
    bins: int,
    readings: StateReadings = "all",
    pain_max: Sequence[float] | None = None,
) -> bytes:
    """:meth:`StateEncoding.key` of a one-off encoding (learners build theirs once per run)."""
    caps = None if pain_max is None else tuple(pain_max)
    return StateEncoding(bins=bins, readings=readings, pain_max=caps).key(obs)


__all__ = [
    "Bins",
    "Discount",
    "TopQ",
    "bin_readings",
    "DeepPainScale",
    "DeepPainScaleField",
    "PainBins",
    "PainScale",
    "PainScaleField",
    "REACH",
    "pain_divisors",
    "Readings",
    "StateEncoding",
    "StateReadings",
    "readings",
    "state_key",
]
