"""Search spaces of agent parameters: what ``cogarch tune`` may try for each field.

Each parameter model declares its space next to its fields, as a class attribute
``SEARCH_SPACE`` (a tuple of :class:`IntRange`, :class:`FloatRange` and :class:`Choice`), each
entry with the reason for its range. A model without one (random's :class:`NoParams`, the deep
agents' so far) has an empty space, and tuning it is an error.

Plain data, no Optuna: the agents declare, :mod:`cogarch.tuning` samples.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class IntRange:
    """An integer field from ``low`` to ``high`` inclusive (``log``: sampled on a log scale)."""

    field: str
    low: int
    high: int
    why: str
    log: bool = False


@dataclass(frozen=True)
class FloatRange:
    """A float field in ``[low, high]``; ``step`` makes it a grid, ``log`` a log scale.

    ``index`` names one element of a tuple field (``vigilance[0]``): the other elements keep
    their values from the resolved parameters.
    """

    field: str
    low: float
    high: float
    why: str
    log: bool = False
    step: float | None = None
    index: int | None = None


@dataclass(frozen=True)
class Choice:
    """A field taking one of ``values`` (None, bool, int, float or str)."""

    field: str
    values: tuple[Any, ...]
    why: str


Dimension = IntRange | FloatRange | Choice
SearchSpace = tuple[Dimension, ...]


def dimension_name(dim: Dimension) -> str:
    """The name a study gives ``dim``: the field, or ``field[i]`` for a tuple element."""
    index = getattr(dim, "index", None)
    return dim.field if index is None else f"{dim.field}[{index}]"


def describe_range(dim: Dimension) -> str:
    """``0.05 to 1, log``, ``2 to 6`` or ``one of null, 0.0``: the range as docs show it."""
    if isinstance(dim, Choice):
        return "one of " + ", ".join("null" if v is None else str(v) for v in dim.values)
    text = f"{dim.low:g} to {dim.high:g}"
    if dim.log:
        text += ", log"
    if isinstance(dim, FloatRange) and dim.step is not None:
        text += f", step {dim.step:g}"
    return text


def search_space(params_cls: type) -> SearchSpace:
    """``params_cls.SEARCH_SPACE``, or ``()`` when the model declares none."""
    space: Sequence[Dimension] = getattr(params_cls, "SEARCH_SPACE", ())
    return tuple(space)


# The dimensions the tabular learners (q, dyna) share, declared once here (their exploration
# fields are shared the same way, in cogarch.agents.reinforcement).
BINS = IntRange(
    "bins", 2, 6,
    why="The state encoding: bins per availability and pain reading. 1 bin is a single state "
    "(a bandit); the default 5 gives Dyna-Q 2,641 states at 10 levels, most of whose pairs a "
    "30,000-step run tries once, and 2 bins 334 (issue 20's audit); above 6 the table only "
    "grows further past what a run can visit.",
)
READINGS = Choice(
    "readings", ("all", "pains", "availability"),
    why="The state encoding's readings (cogarch.rl.StateEncoding): every availability and "
    "pain, the pains only, or the availabilities only; each a named choice, none a superset "
    "that is better by construction (a smaller state is visited more often).",
)
PAIN_BINS = Choice(
    "pain_bins", (None, 2, 3, 4),
    why="Bins of the pain readings apart from the availabilities' (null: the same as bins): "
    "a pain matters mostly above or below its threshold, so a few bins; more than bins' "
    "upper value only grows the table.",
)
DISCOUNT = FloatRange(
    "discount", 0.5, 0.99,
    why="Below 0.5 the return is little more than the next reward, while a chain's deeper "
    "goals pay off several steps later; the model requires < 1, and 0.99 is the largest value "
    "the audit tried.",
)
EXPLORE = FloatRange(
    "explore_fraction", 0.05, 0.9,
    why="The epsilon schedule: the fraction of the run over which epsilon falls to its floor. "
    "0.05 is greedy almost from the start; at 0.9 epsilon is still falling through most of "
    "the scored tail (the last 25 %), so longer is no use.",
)
DEEP_LEARNING_RATE = FloatRange(
    "learning_rate", 1e-5, 1e-2, log=True,
    why="Adam's step for the deep learners: SB3's defaults (1e-4 DQN, 3e-4 PPO) with about two "
    "orders of magnitude either side; above 1e-2 a 64-wide network diverges on these rewards.",
)
GAMMA = FloatRange(
    "gamma", 0.9, 0.999,
    why="The deep learners' discount (SB3's name): a chain's pain returns within tens of steps, "
    "so below 0.9 the deeper goals hardly count; 0.99 is SB3's default.",
)
INITIAL_Q = Choice(
    "initial_q", (None, 0.0),
    why="None: optimistic (1 / (1 - discount), the largest return), so every visible pair is "
    "tried in each state; 0: pessimistic (rewards are >= 0), greedy on what was seen. Values "
    "in between mix the two and add a dimension twelve trials cannot cover.",
)


__all__ = [
    "BINS",
    "DISCOUNT",
    "EXPLORE",
    "INITIAL_Q",
    "PAIN_BINS",
    "READINGS",
    "Choice",
    "Dimension",
    "FloatRange",
    "IntRange",
    "SearchSpace",
    "describe_range",
    "dimension_name",
    "search_space",
]
