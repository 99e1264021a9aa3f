"""TD-FALCON parameters: the reference defaults (``td-falcon.md``), overridable per scenario."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, TypeAlias

from pydantic import Field

from cogarch.agents.base import AgentParams, triple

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


class FalconParams(AgentParams):
    """Defaults are the reference's (Tan, Lu & Xiao 2008 and their released code) unless noted."""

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
    discount: float = Field(
        default=0.5,
        ge=0.0,
        lt=1.0,
        description="Discount gamma: the reference's 0.5 for a reward given every step (0.9 is "
        "its value for a reward only at the end of a trial).",
    )
    initial_q: float = Field(
        default=0.5, ge=0.0, le=1.0, description="Q when the uncommitted node wins."
    )
    epsilon: float = Field(default=0.5, ge=0.0, le=1.0, description="Initial exploration rate.")
    epsilon_decay: float = Field(
        default=0.0005,
        ge=0.0,
        description="Decrease of epsilon per step (the reference's per-trial 0.0005; here every "
        "step ends with a reward, so a step plays the part of a trial).",
    )
    epsilon_min: float = Field(default=0.005, ge=0.0, le=1.0, description="Floor of epsilon.")
    reward: Literal["level", "change"] = Field(
        default="level",
        description="level: r = 1 - P_p after the step; change: r = 0.5 + (P_before - P_after)/2. "
        "Both clipped to [0, 1].",
    )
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
