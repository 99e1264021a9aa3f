"""TD-FALCON parameters: the reference defaults (``td-falcon.md``), overridable per scenario.

``preset`` names a set of defaults; fields given explicitly override it. ``reference`` (the
default) is the reference's network and its adaptation to a continuing task (targets in [0, 1],
epsilon by run fraction); ``cogarch-0.1`` is cogarch 0.1's adaptation (unscaled target with
gamma 0.5, epsilon falling 0.0005 per step, the reward 1 - P_p clipped to [0, 1]), kept so old
results can be rerun.
"""

from __future__ import annotations

from collections.abc import Mapping

from typing import Any, ClassVar, Literal, TYPE_CHECKING, TypeAlias

from pydantic import Field

from cogarch.agents import search
from cogarch.agents.base import AgentParams, triple
from cogarch.rl import (
    EPSILON_FLOOR,
    EPSILON_START,
    EXPLORE_FRACTION,
    Epsilon,
    EpsilonDecay,
    EpsilonMin,
    ExploreFraction,
    PainScaleField,
    RewardMode,
)

#: Choice parameters must be positive: alpha_k + |w_jk| divides, and |w_jk| may be 0.
if TYPE_CHECKING:  # to a type checker each is a plain (S, A, R) triple
    PositiveTriple: TypeAlias = tuple[float, float, float]
    NonNegativeTriple: TypeAlias = tuple[float, float, float]
    UnitTriple: TypeAlias = tuple[float, float, float]
else:
    PositiveTriple = triple(gt=0.0)
    NonNegativeTriple = triple(ge=0.0)
    UnitTriple = triple(ge=0.0, le=1.0)
#: Most category nodes: each holds a row per channel, so this bounds the network's memory.
MAX_CAPACITY = 1_000_000

FalconPreset = Literal["reference", "cogarch-0.1"]

#: The reference's values and cogarch's adaptation of them as of issue 28, every field pinned,
#: so ``falcon@reference`` keeps them whatever the defaults become.
FALCON_REFERENCE: dict[str, Any] = {
    "rule": "q", "bounded": True, "direct_access": False, "choice_alpha": (0.1, 0.1, 0.1),
    "beta": 1.0, "contribution": (1.0, 1.0, 1.0), "vigilance": (0.2, 0.2, 0.5),
    "performance_vigilance": (0.0, 0.0, 0.0), "overwrite": "state", "track_step": 0.001,
    "td_alpha": 0.5, "target": "scaled", "discount": 0.9, "initial_q": 0.5, "epsilon": 0.5,
    "explore_fraction": 0.5, "epsilon_decay": None, "epsilon_min": 0.005, "reward": "level",
    "pain_scale": "reach", "capacity": 9999, "initial_capacity": 256, "da_alpha": 0.001,
    "da_vigilance": (0.25, 0.1, 0.5), "top_q": 5,
}
#: Field values of each preset, every field pinned (the default is ``preset``'s default;
#: another setting becomes the default as a preset of its own named there).
FALCON_PRESETS: dict[str, dict[str, Any]] = {
    "reference": FALCON_REFERENCE,
    "cogarch-0.1": {
        **FALCON_REFERENCE,
        "target": "unscaled",
        "discount": 0.5,
        "epsilon_decay": 0.0005,
        "reward": "clipped",
    },
}


class FalconParams(AgentParams):
    """Defaults are the reference's (Tan, Lu & Xiao 2008 and their released code) unless noted."""

    PRESETS: ClassVar[Mapping[str, Mapping[str, Any]]] = FALCON_PRESETS

    preset: FalconPreset = Field(
        default="reference",
        description="Named defaults: reference (default) or cogarch-0.1 (the 0.1 release's "
        "adaptation); explicit fields override the preset.",
    )

    rule: Literal["q", "sarsa"] = Field(
        default="q", description="TD rule: Q-learning (reference default) or SARSA."
    )
    bounded: bool = Field(
        default=True,
        description="Bounded rule Q += alpha*TD*(1-Q), in [0, 1]; False: Q += alpha*TD, clipped.",
    )
    direct_access: bool = Field(
        default=False,
        description="Direct code access: one search (A = all ones, R = (1, 0)) picks the action.",
    )
    choice_alpha: PositiveTriple = Field(
        default=(0.1, 0.1, 0.1), description="Choice parameters (S, A, R)."
    )
    beta: float = Field(
        default=1.0, gt=0.0, le=1.0, description="Template learning rate (1 = fast)."
    )
    contribution: NonNegativeTriple = Field(
        default=(1.0, 1.0, 1.0), description="Channel contributions gamma_k in the choice function."
    )
    vigilance: UnitTriple = Field(
        default=(0.2, 0.2, 0.5), description="Learning vigilance (S, A, R)."
    )
    performance_vigilance: UnitTriple = Field(
        default=(0.0, 0.0, 0.0), description="Vigilance while reading Q values (S, A, R)."
    )
    overwrite: Literal["state", "state_action"] = Field(
        default="state",
        description="Reference-code rule on a reset: overwrite the node when its state matches "
        "exactly (state), or only when its action matches too (state_action).",
    )
    track_step: float = Field(default=0.001, gt=0.0, description="Match-tracking step on rho_S.")
    td_alpha: float = Field(default=0.5, gt=0.0, le=1.0, description="TD learning rate.")
    target: Literal["scaled", "immediate", "unscaled"] = Field(
        default="scaled",
        description="TD target: scaled (1 - gamma) r + gamma max Q' (in [0, 1], as the bounded "
        "rule assumes); immediate r (the reference's per-step scheme, no bootstrapping); "
        "unscaled r + gamma max Q' (cogarch 0.1, reaches 1 + gamma).",
    )
    discount: float = Field(
        default=0.9,
        ge=0.0,
        lt=1.0,
        description="Discount gamma: the reference's 0.9, its value for the bootstrapping "
        "(delayed-reward) scheme; unused by the immediate target.",
    )
    initial_q: float = Field(
        default=0.5, ge=0.0, le=1.0, description="Q when the uncommitted node wins."
    )
    epsilon: Epsilon = EPSILON_START
    explore_fraction: ExploreFraction = Field(
        default=EXPLORE_FRACTION,
        description="Fraction of the run over which epsilon falls linearly to its floor (the "
        "reference reaches its floor after 990 of 2,000 trials).",
    )
    epsilon_decay: EpsilonDecay = Field(
        default=None,
        description="If set, epsilon falls by this much per step instead (cogarch 0.1: 0.0005, "
        "the reference's per-trial decrement applied per step).",
    )
    epsilon_min: EpsilonMin = EPSILON_FLOOR
    reward: RewardMode = Field(
        default="level",
        description="level: r = 1 - P_p / B after the step, B the sum of the pains' divisors "
        "(pain_scale; the shared reward scaled into [0, 1], 0 above B); change: r = 0.5 + "
        "(P_before - P_after) / (2 B); clipped: 1 - P_p clipped to [0, 1] (cogarch 0.1).",
    )
    pain_scale: PainScaleField = "reach"
    capacity: int = Field(
        default=9999, ge=1, le=MAX_CAPACITY, description="Most category nodes (reference: 9999)."
    )
    initial_capacity: int = Field(
        default=256, ge=1, le=MAX_CAPACITY,
        description="Rows allocated at reset; doubled when full.",
    )
    da_alpha: float = Field(
        default=0.001, gt=0.0, description="Choice parameter of every channel under direct access."
    )
    da_vigilance: UnitTriple = Field(
        default=(0.25, 0.1, 0.5), description="Learning vigilance (S, A, R) under direct access."
    )
    top_q: int = Field(default=5, ge=1, le=50, description="Candidates listed in trace events.")

    #: What ``cogarch tune falcon`` searches (:mod:`cogarch.agents.search`).
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.FloatRange(
            "td_alpha", 0.05, 1.0, log=True,
            why="TD learning rate: the model's upper bound is 1; below 0.05 a node's Q barely "
            "moves in the visits a run gives it. Log scale.",
        ),
        search.FloatRange(
            "vigilance", 0.0, 0.8, index=0,
            why="rho_S, the state field's learning vigilance (the A and R ones keep their "
            "values): 0 lets one node code many states, higher values split states into finer "
            "categories; the reference uses 0.2, and near 1 every distinct reading is a node "
            "of its own, a table with more states than the run can visit.",
        ),
        search.DISCOUNT,
        search.EXPLORE,
        search.FloatRange(
            "initial_q", 0.0, 1.0,
            why="Q of the uncommitted node: the bounded rule keeps Q in [0, 1], so the whole "
            "interval, from pessimistic to optimistic.",
        ),
    )
