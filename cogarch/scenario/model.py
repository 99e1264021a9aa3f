"""Scenario format v1 as pydantic models: the public contract users write in YAML.

The models check shapes, types and value ranges; cross-references between fields (unknown
names, cycles, stages) are checked in :mod:`cogarch.scenario.checks`, which also reports the
field path so the loader can point at the line and column.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, get_args

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    SerializationInfo,
    SerializerFunctionWrapHandler,
    StringConstraints,
    Tag,
    field_validator,
    model_serializer,
)

from cogarch.errors import FieldError

#: The limits of a run, kept here only: every reader and command checks against these.
MAX_STEPS = 100_000_000
SEED_BITS = 63
#: Seeds are 0 to ``SEED_BOUND - 1`` (numpy's generators take any such integer).
SEED_BOUND = 2**SEED_BITS
MAX_NAME_LENGTH = 64
MAX_ITEMS = 1_000
#: Largest pain value or rate: sums over MAX_ITEMS pains stay finite, so every result is.
MAX_PAIN = 1e6
#: Smallest positive rate: the world keeps pains to 12 decimal places (cogarch.world.core), so a
#: smaller rate would be rounded away; 1e-9 still moves a pain by 0.1 in MAX_STEPS steps.
MIN_RATE = 1e-9
#: Largest resource count (units used at the start, units restored by a rule).
MAX_UNITS = 10**9
#: Largest chain: a built-in ``paper-N`` and a sweep's or reproduction's ``levels``.
MAX_LEVELS = 200
#: Most seeds of one sweep, comparison or reproduction cell.
MAX_SEEDS = 10_000
#: Most parallel runs: each is a process (or a Dask task); more only exhausts memory.
MAX_WORKERS = 1_024

#: Units a rule consumes of one resource (``consumes: {stone: 4}``).
Units = Annotated[int, Field(ge=1, le=MAX_UNITS)]

#: Names are identifiers: they appear in labels such as ``Eat@Food`` and ``pain:hunger``.
Name = Annotated[
    str,
    StringConstraints(
        min_length=1, max_length=MAX_NAME_LENGTH, pattern=r"^[A-Za-z][A-Za-z0-9_\-]*$"
    ),
]


def _shape(value: Any) -> str | None:
    """Which form of a name-or-names field ``value`` has (None: none; pydantic says so)."""
    if isinstance(value, str):
        return "name"
    if isinstance(value, list):
        return "list"
    if isinstance(value, dict):
        return "map"
    return None


#: ``consumes``: a name (one unit), a list of names (one unit each) or a mapping name: units.
#: Tagged by shape, so a bad value is reported by the one form it has, not by all three.
Consumed = Annotated[
    Annotated[Name, Tag("name")]
    | Annotated[list[Name], Tag("list")]
    | Annotated[dict[Name, Units], Tag("map")],
    Discriminator(_shape),
]
#: ``requires``: a name or a list of names.
Required = Annotated[
    Annotated[Name, Tag("name")] | Annotated[list[Name], Tag("list")],
    Discriminator(_shape),
]
Mode = Literal["normal", "graded"]
MODES: tuple[Mode, ...] = get_args(Mode)


class _Strict(BaseModel):
    # Lax here so Python callers may pass tuples etc.; the YAML loader validates with
    # strict=True so a quoted "4" is not a number. inf/nan are never meaningful values.
    model_config = ConfigDict(extra="forbid", frozen=True, strict=False, allow_inf_nan=False)


class PainSpec(_Strict):
    """A primitive pain: grows by ``rate`` every step, capped at ``max``."""

    rate: float = Field(ge=0.0, le=MAX_PAIN, description="Growth per step.")
    threshold: float = Field(
        default=0.2, ge=0.0, le=MAX_PAIN, description="Below it the pain does not win attention."
    )
    max: float = Field(default=1.0, gt=0.0, le=MAX_PAIN, description="Cap of the pain value.")
    initial: float = Field(default=0.0, ge=0.0, le=MAX_PAIN, description="Value at step 0.")

    @field_validator("rate")
    @classmethod
    def _rate_on_the_grid(cls, rate: float) -> float:
        if 0.0 < rate < MIN_RATE:
            raise ValueError(
                f"expected 0 or at least {MIN_RATE:g} (pains are kept to 12 decimal places)"
            )
        return rate


class ResourceSpec(_Strict):
    """A resource c with availability f_c = exp(-k_c / tau_c)."""

    tau: float = Field(gt=0.0, description="Scaling factor of the availability.")
    initial_used: int = Field(default=0, ge=0, le=MAX_UNITS, description="k_c at step 0.")


class RuleSpec(_Strict):
    """One (sensor, motor) pair that does something; every other pair does nothing."""

    sensor: Name
    motor: Name
    relieves: Name | None = Field(default=None, description="Primitive pain it lowers.")
    restores: Name | None = Field(default=None, description="Resource it restores.")
    consumes: Consumed | None = Field(
        default=None,
        description=(
            "Resource(s) it uses: a name (one unit), a list of names (one unit each) or a "
            "mapping name: units; the rule succeeds only if every one is found."
        ),
    )
    requires: Required | None = Field(
        default=None,
        description=(
            "Resource(s) it needs but keeps (a tool, a place): the rule succeeds only if each "
            "is found, and using it leaves it as it was."
        ),
    )
    amount: float | None = Field(
        default=None,
        gt=0.0,
        le=MAX_UNITS,
        description=(
            "How much pain it relieves and/or how many units it restores; "
            "default: all of it (pain to 0, k to 0)."
        ),
    )


    def uses(self) -> dict[str, int]:
        """Every consumed resource with the units one success uses, in the file's order."""
        c = self.consumes
        if c is None:
            return {}
        if isinstance(c, str):
            return {c: 1}
        if isinstance(c, list):
            return dict.fromkeys(c, 1)
        return dict(c)

    def needs(self) -> list[str]:
        """Every required (kept) resource, in the file's order."""
        r = self.requires
        return [] if r is None else [r] if isinstance(r, str) else list(r)

    @model_serializer(mode="wrap")
    def _without_unset_requires(
        self, handler: SerializerFunctionWrapHandler, info: SerializationInfo
    ) -> dict[str, Any]:
        # A rule that requires nothing dumps as it did before ``requires`` existed, so the
        # scenario hash (and every run id, checkpoint and result file named by it) of a
        # scenario written for the one-resource format is unchanged.
        data: dict[str, Any] = handler(self)
        if self.requires is None:
            data.pop("requires", None)
        return data


class StageSpec(_Strict):
    """From step ``at`` on, the named sensors (and motors) are visible."""

    at: int = Field(ge=0)
    add: list[Name] = Field(min_length=1, max_length=2 * MAX_ITEMS)


class EnvironmentSpec(_Strict):
    mode: Mode = "normal"
    stages: list[StageSpec] | None = Field(
        default=None,
        max_length=MAX_ITEMS,
        description="Graded only. Default: chain order, two levels at 0, one more per `every`.",
    )
    every: int = Field(
        default=500, gt=0, description="Steps between default stages (graded, no `stages`)."
    )


class WorldSpec(_Strict):
    """A world simulated by another program: ``kind: crafter`` (the built-in ``crafter``)."""

    kind: Literal["crafter"]
    area: int = Field(default=64, ge=16, le=256, description="Side of Crafter's square map.")
    length: int = Field(
        default=10_000, ge=1, le=MAX_STEPS, description="Steps after which an episode ends."
    )
    actions: Literal["macro", "primitive"] = Field(
        default="macro",
        description="Motors: cogarch's macro-actions, or Crafter's 17 primitive actions.",
    )


class Scenario(_Strict):
    """A whole scenario file (format 1)."""

    format: Literal[1]
    name: Name
    description: str = ""
    seed: int = Field(default=1, ge=0, lt=SEED_BOUND)
    steps: int = Field(gt=0, le=MAX_STEPS)
    sensors: list[Name] = Field(min_length=1, max_length=MAX_ITEMS)
    motors: list[Name] = Field(min_length=1, max_length=MAX_ITEMS)
    pains: dict[Name, PainSpec] = Field(min_length=1, max_length=MAX_ITEMS)
    resources: dict[Name, ResourceSpec] = Field(default_factory=dict, max_length=MAX_ITEMS)
    rules: list[RuleSpec] = Field(min_length=1, max_length=MAX_ITEMS)
    environment: EnvironmentSpec = Field(default_factory=EnvironmentSpec)
    agents: dict[Name, dict[str, Any]] = Field(
        default_factory=dict, description="Per-agent parameter overrides, validated per agent."
    )
    world: WorldSpec | None = Field(
        default=None,
        description="Who simulates the world: absent for cogarch's own resource world.",
    )

    @model_serializer(mode="wrap")
    def _without_unset_world(
        self, handler: SerializerFunctionWrapHandler, info: SerializationInfo
    ) -> dict[str, Any]:
        # A resource world dumps as it did before ``world`` existed: same hash, same run ids.
        data: dict[str, Any] = handler(self)
        if self.world is None:
            data.pop("world", None)
        return data


def check_steps(steps: int, *, field: str = "steps") -> int:
    """``steps`` if it is 1 to :data:`MAX_STEPS`, else a :class:`FieldError` naming ``field``."""
    if not 1 <= steps <= MAX_STEPS:
        raise FieldError(field, f"expected 1 to {MAX_STEPS:,}", value=str(steps))
    return steps


def check_seed(seed: int, *, field: str = "seed") -> int:
    """``seed`` if it is 0 to ``SEED_BOUND - 1``, else a :class:`FieldError` naming ``field``."""
    if not 0 <= seed < SEED_BOUND:
        raise FieldError(field, f"expected 0 to 2**{SEED_BITS} - 1", value=str(seed))
    return seed


def check_seed_count(seeds: int, *, field: str = "seeds") -> int:
    """``seeds`` if it is 1 to :data:`MAX_SEEDS`, else a :class:`FieldError` naming ``field``."""
    if not 1 <= seeds <= MAX_SEEDS:
        raise FieldError(field, f"expected 1 to {MAX_SEEDS:,}", value=str(seeds))
    return seeds


def check_workers(workers: int, *, field: str = "workers") -> int:
    """``workers`` if it is 1 to :data:`MAX_WORKERS`, else a :class:`FieldError`."""
    if not 1 <= workers <= MAX_WORKERS:
        raise FieldError(field, f"expected 1 to {MAX_WORKERS:,}", value=str(workers))
    return workers


def seed_in_range(seed: object) -> bool:
    """True for an int (not a bool) from 0 to ``SEED_BOUND - 1``."""
    return isinstance(seed, int) and not isinstance(seed, bool) and 0 <= seed < SEED_BOUND


def check_mode(mode: str, *, field: str = "mode") -> Mode:
    """``mode`` if it is one of :data:`MODES`, else a :class:`FieldError` naming ``field``."""
    if mode not in MODES:
        raise FieldError(field, "expected " + " or ".join(MODES), value=repr(mode))
    return mode
