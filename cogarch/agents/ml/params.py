"""Parameters of the motivated-learning agent: every constant of its formulas, with defaults.

A scenario may override any of them in its ``agents.ml`` block; unknown keys are errors
(:class:`~cogarch.agents.base.AgentParams` forbids extras). docs/ml-agent.md explains each
choice and what the paper leaves open.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar, Literal

from pydantic import (
    Field,
    SerializationInfo,
    SerializerFunctionWrapHandler,
    field_validator,
    model_serializer,
)
from pydantic_core import PydanticCustomError

from cogarch.agents import search
from cogarch.agents.base import AgentParams

Preset = Literal["paper", "extended"]
#: What each preset sets for the fields the input leaves out. docs/ml-agent.md quotes,
#: mechanism by mechanism, the sentence of the paper each one follows or departs from.
PRESETS: dict[str, dict[str, Any]] = {
    # The paper: act on a pain only while it is above its threshold; below every threshold the
    # agent is curious, and curiosity never tires.
    "paper": {"boredom_passes": "never"},
    # cogarch's extension: curiosity is bored after two barren passes, and the bored agent
    # keeps serving its strongest primitive pain below threshold.
    "extended": {"boredom_passes": 2},
}


class MLParams(AgentParams):
    """Learning rates, thresholds, the bias formula and the exploration budget."""

    PRESETS: ClassVar[Mapping[str, Mapping[str, Any]]] = PRESETS

    preset: Preset = Field(
        default="paper",
        description=(
            "paper: the paper's rules (act on a pain only above its threshold, curiosity "
            "otherwise, never bored); extended: curiosity tires and the bored agent serves its "
            "strongest pain below threshold. Fields set explicitly override the preset."
        ),
    )

    initial_weight: float = Field(
        default=0.5, gt=0.0, le=1.0,
        description="Weight of an edge the first time its effect is observed.",
    )
    eta: float = Field(
        default=0.2, gt=0.0, le=1.0,
        description="Strengthening rate on an observed effect: w += eta * (1 - w).",
    )
    eta_failure: float = Field(
        default=0.1, gt=0.0, lt=1.0,
        description=(
            "Weakening rate on an expected effect that did not happen: w -= eta_failure * w."
        ),
    )
    min_weight: float = Field(
        default=0.01, gt=0.0, le=1.0,
        description="Floor of a learned edge's weight: random failures never erase an edge.",
    )
    abstract_threshold: float = Field(
        default=0.4, ge=0.0, le=1.0,
        description="An abstract pain below this does not compete for attention.",
    )
    bias_max: float = Field(
        default=1.0, gt=0.0, le=10.0,
        description="Upper bound of an abstract pain's bias b_c.",
    )
    bias_scale: float = Field(
        default=5.0, gt=0.0,
        description=(
            "b_c = bias_max * (1 - exp(-(importance + difficulty_weight * difficulty)"
            " / bias_scale))."
        ),
    )
    difficulty_weight: float = Field(
        default=1.0, ge=0.0,
        description="How much one failed attempt to get c counts against one useful use of c.",
    )
    scarce: float = Field(
        default=0.5, gt=0.0, le=1.0,
        description=(
            "The planner restores a goal's input first when its availability is below this."
        ),
    )
    boredom_passes: int | Literal["never"] = Field(
        default="never",
        description=(
            "Curiosity is bored after this many passes over the visible pairs in a row that "
            "taught nothing new (0 to 10,000; 0: never curious; never: never bored); a new "
            "stage renews it. Unset: the preset's (paper: never, extended: 2)."
        ),
    )

    explore: Literal["passes", "context"] = Field(
        default="passes",
        description=(
            "What curiosity tries. passes: the paper's rule, passes over the visible pairs in "
            "random order, newest first (both presets); context: before the passes, the tries "
            "that put a pair where its unknown effect can show (a consumer where its use "
            "reduces a pain, a known consumer of a full resource whose restorer is unknown, "
            "the known goals when a stage introduces a resource), and a new stage's pairs of a "
            "sensor and motor that appeared together first (docs/ml-agent.md, 'Exploration "
            "that scales')."
        ),
    )

    curiosity_share: float = Field(
        default=0.0, ge=0.0, le=1.0,
        description=(
            "Share of the decisions with a pain at or above its threshold that curiosity takes "
            "anyway, each drawn from the agent's generator (0: the paper's rule, curious only "
            "when every pain is below its threshold). For worlds whose needs are almost always "
            "above threshold, so the paper's agent is almost never curious (docs/crafter.md, "
            "'Why ML stops at the table')."
        ),
    )

    #: What ``cogarch tune ml`` (and ``ml@extended``) searches (:mod:`cogarch.agents.search`):
    #: the numeric constants of the formulas; ``boredom_passes`` is left to the preset, which
    #: is what tells the presets apart.
    SEARCH_SPACE: ClassVar[search.SearchSpace] = (
        search.FloatRange(
            "eta", 0.02, 1.0, log=True,
            why="Strengthening rate: 1 sets a seen effect's weight to 1 at once; below 0.02 an "
            "edge needs over a hundred observations to approach 1. Log scale.",
        ),
        search.FloatRange(
            "eta_failure", 0.01, 0.5, log=True,
            why="Weakening rate on a failed expectation: above 0.5 two random failures halve an "
            "edge twice over; below 0.01 failures are all but ignored. Log scale.",
        ),
        search.FloatRange(
            "initial_weight", 0.1, 1.0,
            why="Weight of a first-seen edge: the model's upper bound is 1; below 0.1 a new "
            "edge starts near the floor of a learned one (min_weight 0.01).",
        ),
        search.FloatRange(
            "abstract_threshold", 0.05, 0.9,
            why="An abstract pain below this does not compete: near 0 every abstract pain "
            "competes, near 1 almost none does.",
        ),
        search.FloatRange(
            "scarce", 0.2, 0.9,
            why="The planner restores an input first below this availability; the oracle's "
            "searched grid (0.3 to 0.9), widened down to 0.2 for a learner that acts later.",
        ),
        search.FloatRange(
            "bias_scale", 0.5, 20.0, log=True,
            why="Scale of the bias formula: at 0.5 one use of a resource nearly saturates its "
            "bias, at 20 it takes tens of uses. Log scale.",
        ),
        search.FloatRange(
            "difficulty_weight", 0.0, 5.0,
            why="A failed attempt against a useful use: 0 ignores difficulty, 5 weighs a "
            "failure as five uses.",
        ),
    )

    @model_serializer(mode="wrap")
    def _without_default_share(
        self, handler: SerializerFunctionWrapHandler, info: SerializationInfo
    ) -> dict[str, Any]:
        # The paper's rule (share 0) dumps as it did before the option existed, so every record
        # (its ``params``) of a run that does not use it is unchanged byte for byte.
        data: dict[str, Any] = handler(self)
        if self.curiosity_share == 0.0:
            data.pop("curiosity_share", None)
        return data

    @field_validator("boredom_passes", mode="before")
    @classmethod
    def _passes(cls, value: object) -> object:
        """One clear message for the union (an integer 0 to 10,000, or ``never``)."""
        if value == "never" and isinstance(value, str):
            return value
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= 10_000:
            raise PydanticCustomError(
                "boredom_passes",
                "expected an integer from 0 to 10,000 or never, got {value}",
                {"value": repr(value)},
            )
        return value

    @property
    def boredom(self) -> float:
        """Barren passes before boredom as used: ``math.inf`` when curiosity never tires."""
        value = self.boredom_passes
        return math.inf if value == "never" else float(value)
