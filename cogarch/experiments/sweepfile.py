"""The sweep spec (levels x modes x agents x seeds), its YAML file, and its expansion into runs.

A sweep file is read with the scenario loader's machinery (safe YAML, no aliases or tags,
duplicate keys refused, positions kept), so its mistakes are reported the same way:
``FILE:LINE:COLUMN: field: reason``. Example::

    format: 1
    name: paper-fig3
    levels: [6, 10]            # built-in chains (cogarch.scenario.builtin.chain_scenario)
    scenarios: [my-world.yaml] # and/or scenario files or built-in names, relative to this file
    modes: [graded]            # default: each scenario's own mode
    agents: [ml, falcon]       # the default
    seeds: 5                   # a count (derived from base_seed) or an explicit list [1, 2, 3]
    base_seed: 0
    steps: 20000               # default: each scenario's own length

With neither ``levels`` nor ``scenarios`` the sweep runs the paper's sizes, levels 6, 10, 14
and 18 (as ``cogarch sweep`` with no file does).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PlainValidator,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

from cogarch.agents import AgentSpec
from cogarch.errors import FieldError, ScenarioError, UsageError
from cogarch.experiments.tasks import derive_seeds
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import (
    MAX_LEVELS,
    MAX_SEEDS,
    MAX_STEPS,
    SEED_BITS,
    SEED_BOUND,
    Mode,
    Scenario,
    seed_in_range,
)

if TYPE_CHECKING:
    from cogarch.scenario.located import LocatedYAML

#: What a sweep runs when it names no agents, and no levels or scenarios.
DEFAULT_AGENTS = ("ml", "falcon")
DEFAULT_LEVELS = (6, 10, 14, 18)


class SweepFileError(ScenarioError):
    """A sweep file that cannot be used; same ``FILE:LINE:COL: field: reason`` form as scenarios."""

    document = "sweep file"


def _check_seeds(value: Any) -> int | list[int]:
    """A seed count (1 to MAX_SEEDS) or a non-empty list of distinct seeds; one clear message."""

    def is_int(v: Any) -> bool:
        return isinstance(v, int) and not isinstance(v, bool)

    if is_int(value):
        if not 1 <= value <= MAX_SEEDS:
            raise ValueError(f"a seed count must be 1 to {MAX_SEEDS:,}, got {value}")
        return int(value)
    if isinstance(value, list | tuple):
        if not value:
            raise ValueError("empty seed list (give a count, e.g. 5, or at least one seed)")
        for v in value:
            if not seed_in_range(v):
                raise ValueError(f"seeds must be integers 0 to 2**{SEED_BITS} - 1, got {v!r}")
        return _unique([int(v) for v in value], "seed")
    raise ValueError(f"expected a seed count (e.g. 5) or a list of seeds, got {value!r}")


class SweepSpec(BaseModel):
    """Which runs a sweep makes: the product of scenarios, modes, agents and seeds."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    format: Literal[1] = 1
    name: str = Field(default="sweep", pattern=r"^[A-Za-z][A-Za-z0-9_.-]*$")
    levels: list[Annotated[int, Field(ge=1, le=MAX_LEVELS)]] = []
    scenarios: list[Annotated[str, Field(min_length=1)]] = []
    modes: list[Mode] | None = None
    agents: list[str] = Field(default_factory=lambda: list(DEFAULT_AGENTS), min_length=1)
    seeds: Annotated[int | list[int], PlainValidator(_check_seeds)] = 5
    base_seed: Annotated[int, Field(ge=0, lt=SEED_BOUND)] = 0
    steps: Annotated[int, Field(ge=1, le=MAX_STEPS)] | None = None
    #: The file this spec was read from, with positions, so a scenario entry that names no
    #: file and no built-in world is reported at its line (None: no file, or the flags
    #: replaced the file's ``scenarios``).
    _doc: LocatedYAML | None = PrivateAttr(default=None)

    @field_validator("agents")
    @classmethod
    def _known_agents(cls, agents: list[str]) -> list[str]:
        for name in agents:
            try:
                AgentSpec.parse(name)
            except FieldError as exc:
                raise ValueError(exc.reason) from None
        return _unique(agents, "agent")

    @field_validator("modes")
    @classmethod
    def _modes(cls, modes: list[Mode] | None) -> list[Mode] | None:
        if modes is not None and not modes:
            raise ValueError("empty list of modes (leave the key out for each scenario's own)")
        return None if modes is None else _unique(modes, "mode")

    @field_validator("levels")
    @classmethod
    def _levels(cls, levels: list[int]) -> list[int]:
        return _unique(levels, "level")

    @model_validator(mode="before")
    @classmethod
    def _default_levels(cls, data: Any) -> Any:
        """Neither levels nor scenarios: the paper's sizes."""
        if isinstance(data, Mapping) and "levels" not in data and not data.get("scenarios"):
            return {**data, "levels": list(DEFAULT_LEVELS)}
        return data

    @model_validator(mode="after")
    def _something_to_run(self) -> SweepSpec:
        if not self.levels and not self.scenarios:
            raise ValueError("nothing to run: give levels (e.g. [6, 10]) or scenarios")
        return self

    def seed_list(self) -> list[int]:
        """The run seeds, in seed-index order."""
        return (
            list(self.seeds)
            if isinstance(self.seeds, list)
            else derive_seeds(self.base_seed, self.seeds)
        )


def _unique(values: list[Any], what: str) -> list[Any]:
    seen: set[Any] = set()
    for v in values:
        if v in seen:
            raise ValueError(f"{what} {v!r} listed twice")
        seen.add(v)
    return values


def load_sweep(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and validate a sweep file; raise :class:`SweepFileError` listing every problem."""
    from cogarch.scenario.loader import read_yaml_file

    return _sweep(read_yaml_file(path, error=SweepFileError))


def parse_sweep(data: str | bytes, *, source: str = "<string>") -> SweepSpec:
    """Parse sweep text with the scenario loader's safe YAML and located errors."""
    from cogarch.scenario.loader import read_yaml

    return _sweep(read_yaml(data, source=source, error=SweepFileError))


def _sweep(doc: LocatedYAML) -> SweepSpec:
    from cogarch.scenario.checks import validation_issues
    from cogarch.scenario.located import sorted_problems

    problems = list(doc.problems)
    spec: SweepSpec | None = None
    if not problems:
        try:
            spec = SweepSpec.model_validate(doc.data, strict=True)
        except ValidationError as exc:
            issues = validation_issues(exc, SweepSpec)
            problems = doc.problems_for([(path, _plain(reason)) for path, reason in issues])
    if problems or spec is None:
        raise SweepFileError(sorted_problems(problems))
    spec._doc = doc
    return spec


def _plain(reason: str) -> str:
    """Our validators' messages without pydantic's ``Value error,`` prefix."""
    return reason.removeprefix("Value error, ")


def override(spec: SweepSpec | None, **flags: Any) -> SweepSpec:
    """``spec`` with the given command-line values (None = not given) put over it.

    A bad value is a :class:`FieldError` naming the field (``agents``, ``seeds``, ...).
    """
    given = {k: v for k, v in flags.items() if v is not None}
    data = {**(spec.model_dump(exclude_unset=True) if spec is not None else {}), **given}
    try:
        out = SweepSpec.model_validate(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        field = str(err["loc"][0]) if err["loc"] else "sweep"
        reason = _plain(str(err["msg"]))
        if err["type"] == "missing":
            reason = "required (give it on the command line or in the sweep file)"
        raise FieldError(field, reason) from None
    if spec is not None and "scenarios" not in given:
        out._doc = spec._doc  # the file's scenario entries, still at their lines
    return out


def scenarios_of(spec: SweepSpec, *, base_dir: Path | None = None) -> list[Scenario]:
    """The sweep's scenarios: built-in chains for ``levels``, then each of ``scenarios``.

    Scenario files are resolved relative to ``base_dir`` (the sweep file's folder). An entry
    that is no file and no built-in name (or bad built-in options) is a :class:`SweepFileError`
    at its line in the sweep file; a scenario file's own mistakes are reported in that file.
    """
    from cogarch.agents import parameter_models
    from cogarch.scenario.builtin import chain_scenario, resolve_scenario

    out = [chain_scenario(n) for n in spec.levels]
    for i, entry in enumerate(spec.scenarios):
        candidate = (base_dir / entry) if base_dir is not None else Path(entry)
        named = str(candidate) if candidate.is_file() else entry
        try:
            out.append(resolve_scenario(named, agent_models=parameter_models))
        except ScenarioError as exc:
            if spec._doc is None or Path(named).is_file():
                raise
            reason = str(exc).removeprefix("error: ")
            raise SweepFileError(spec._doc.problems_for([(("scenarios", i), reason)])) from None
    names = [s.name for s in out]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise UsageError(f"sweep {spec.name}: two scenarios are both named {dup!r}")
    return out


def plan(
    spec: SweepSpec,
    *,
    base_dir: Path | None = None,
    overrides: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[RunSpec]:
    """Every run of the sweep, in a fixed order: scenario, mode, agent, seed index.

    ``overrides`` maps an agent name to parameter values set for its runs.
    """
    seeds = spec.seed_list()
    tasks: list[RunSpec] = []
    for scenario in scenarios_of(spec, base_dir=base_dir):
        modes: list[Mode | None] = list(spec.modes) if spec.modes else [None]
        for mode in modes:
            for agent in spec.agents:
                for i, seed in enumerate(seeds):
                    tasks.append(
                        RunSpec.build(
                            scenario,
                            agent=agent,
                            mode=mode,
                            seed_index=i,
                            seed=seed,
                            steps=spec.steps,
                            overrides=(overrides or {}).get(AgentSpec.parse(agent).name),
                        )
                    )
    return tasks
