"""What every reinforcement learner in cogarch shares, below both the agents and the Gymnasium env.

One package, so TD-FALCON, tabular Q, Dyna-Q, DQN, PPO and any learner on :mod:`cogarch.gym` see
the same signal, read the same state and explore on the same schedule, and a difference between
them is a difference of learner:

- **Reward** (:mod:`cogarch.rl.rewards`): r = 1 - P_p after the step, an exact decreasing affine
  function of the score (the summed primitive pain) in every world, never clipped; a learner with
  a bounded reward field scales it by the world's bound (:func:`bounded_reward`).
- **Readings and state encodings** (:mod:`cogarch.rl.state`): availabilities and pains over
  their caps; the tabular learners' binned state as a named, documented choice.
- **Observation vector** (:mod:`cogarch.rl.observation`): the flat float32 vector of the deep
  learners and the Gymnasium env.
- **Exploration** (:mod:`cogarch.rl.explore`): the epsilon schedule and masked epsilon-greedy.
- **Events** (:mod:`cogarch.rl.events`): the step-event fields of an RL step.

It imports only the world and the events (numpy and pydantic, no gymnasium, no torch).
"""

from __future__ import annotations

from cogarch.rl.events import rl_event, top_candidates
from cogarch.rl.explore import (
    EPSILON_FLOOR,
    EPSILON_START,
    EXPLORE_FRACTION,
    Epsilon,
    EpsilonDecay,
    EpsilonMin,
    EpsilonSchedule,
    ExploreFraction,
    ExploreParams,
    epsilon_greedy,
    greedy_index,
)
from cogarch.rl.observation import ObservationLayout, deep_reading
from cogarch.rl.state import (
    Bins,
    DeepPainScale,
    DeepPainScaleField,
    Discount,
    TopQ,
    PainBins,
    REACH,
    PainScale,
    PainScaleField,
    Readings,
    StateEncoding,
    StateReadings,
    pain_divisors,
    reward_bound,
    readings,
    state_key,
)
from cogarch.rl.rewards import (
    REWARD_HELP,
    Reward,
    RewardMode,
    bounded_reward,
    reward,
    scaled_reward,
)

__all__ = [
    "EPSILON_FLOOR",
    "EPSILON_START",
    "EXPLORE_FRACTION",
    "REWARD_HELP",
    "Bins",
    "DeepPainScale",
    "DeepPainScaleField",
    "Discount",
    "Epsilon",
    "EpsilonDecay",
    "EpsilonMin",
    "EpsilonSchedule",
    "ExploreFraction",
    "ExploreParams",
    "ObservationLayout",
    "PainBins",
    "PainScale",
    "PainScaleField",
    "REACH",
    "Readings",
    "Reward",
    "TopQ",
    "RewardMode",
    "StateEncoding",
    "StateReadings",
    "bounded_reward",
    "deep_reading",
    "scaled_reward",
    "epsilon_greedy",
    "greedy_index",
    "pain_divisors",
    "reward_bound",
    "readings",
    "reward",
    "rl_event",
    "state_key",
    "top_candidates",
]
