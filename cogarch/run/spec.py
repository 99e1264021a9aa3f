"""What one run is (:class:`RunSpec`): scenario, agent, parameters, mode, seed, steps.

Every command, sweep, reproduction, benchmark and tool builds its runs through
:meth:`RunSpec.build`, which fills the defaults from the scenario (its mode, seed and steps),
checks the limits of :mod:`cogarch.scenario.model` and validates the agent's parameters (the
scenario's ``agents.NAME`` block, then the agent spec's preset, then ``--set`` values). Bad
values raise :class:`~cogarch.errors.FieldError` naming the field; the CLI maps it to a flag.

A spec carries the whole scenario as JSON-able data, so it can be shipped to another process or
a Dask worker and rebuilt there. Its ``run_id`` names everything the result depends on, so a
result file found on disk belongs to exactly one run.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError

from cogarch.agents import AgentParams, AgentSpec, agent_entry
from cogarch.errors import FieldError
from cogarch.scenario.model import Mode, Scenario, check_mode, check_seed, check_steps

#: One parameter override, e.g. ``("eta", 0.3)``; a run keeps them sorted by key.
Override = tuple[str, Any]


def scenario_hash(scenario: Scenario) -> str:
    """SHA-256 of the scenario's canonical JSON: equal hashes, equal worlds."""
    text = json.dumps(scenario.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def resolve_params(
    scenario: Scenario, agent: AgentSpec, overrides: Mapping[str, Any] | None = None
) -> AgentParams:
    """Agent ``agent``'s parameters: the scenario's block, then its preset, then ``overrides``.

    A bad value is a :class:`FieldError` of ``set`` naming the parameter (an unknown one with
    the agent's parameters and a close match), or of ``agent`` when the preset of
    ``NAME@PRESET`` is what is wrong (no ``--set`` was involved).
    """
    from cogarch.scenario.checks import describe_error, did_you_mean, known_list

    _, params_cls = agent_entry(agent.name).classes()
    values = {**scenario.agents.get(agent.name, {}), **agent.overrides(), **(overrides or {})}
    try:
        return params_cls.model_validate(values)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        key = ".".join(str(x) for x in err["loc"]) or "parameters"
        known = list(params_cls.model_fields)
        if err["type"] == "extra_forbidden":
            name = str(err["loc"][0]) if err["loc"] else key
            raise FieldError(
                "set",
                f"agent {agent.name!r} has no parameter {name!r} "
                f"({did_you_mean(name, known)}its parameters: {known_list(known, None)})",
            ) from None
        reason = describe_error(err)
        if key == "preset" and agent.preset is not None and "preset" not in (overrides or {}):
            raise FieldError(
                "agent", f"{agent.label!r}: unknown preset {agent.preset!r} of agent "
                f"{agent.name!r} ({reason})",
            ) from None
        raise FieldError("set", f"agent {agent.name!r} parameter {key}: {reason}") from None


@dataclass(frozen=True)
class RunSpec:
    """Everything one run needs; ``run_id`` is unique per scenario, agent, parameters, mode,
    seed and steps.

    The agent is held once, parsed (:attr:`agent_spec`: its name and the preset this run sets,
    by ``NAME@PRESET`` or ``--set preset=...``); :attr:`overrides` are the other parameter
    values the run sets beyond the scenario's block.
    """

    scenario_name: str
    scenario_hash: str
    agent_spec: AgentSpec
    mode: Mode
    seed_index: int
    seed: int
    steps: int
    scenario: dict[str, Any] = field(repr=False, compare=False, hash=False)
    #: Parameter values set for this run beyond the scenario's block and the preset, by key.
    overrides: tuple[Override, ...] = ()
    #: The agent's parameters as :meth:`build` resolved and checked them (a frozen model),
    #: kept so that a run does not validate them again; None for a built agent's spec.
    resolved: AgentParams | None = field(default=None, repr=False, compare=False, hash=False)

    @property
    def agent(self) -> str:
        """The agent's registry name."""
        return self.agent_spec.name

    @property
    def preset(self) -> str | None:
        """The preset that names the run: the one it sets, else the scenario block's."""
        if self.agent_spec.preset is not None:
            return self.agent_spec.preset
        if any(key == "preset" for key, _ in self.overrides):  # a preset that is not a name
            return None
        block = self.scenario.get("agents", {}).get(self.agent, {}).get("preset")
        return block if isinstance(block, str) else None

    @property
    def label(self) -> str:
        """The agent as records and tables name it: ``ml``, or ``ml@extended`` for a preset."""
        return self.agent if self.preset is None else f"{self.agent}@{self.preset}"

    def set_params(self) -> dict[str, Any]:
        """Every parameter value the run sets beyond the scenario's block: its preset and the
        overrides, by key (what records and checkpoints call ``overrides`` / ``params``)."""
        return dict(sorted({**self.agent_spec.overrides(), **dict(self.overrides)}.items()))

    @property
    def run_id(self) -> str:
        key = f"{self.scenario_hash}|{self.agent}|{self.mode}|{self.seed}|{self.steps}"
        if values := self.set_params():  # runs without overrides keep the ids they always had
            key += "|" + json.dumps(values, sort_keys=True, separators=(",", ":"))
        digest = hashlib.sha256(key.encode("utf-8")).hexdigest()[:10]
        return f"{self.scenario_name}.{self.mode}.{self.label}.s{self.seed_index:03d}.{digest}"

    @classmethod
    def build(
        cls,
        scenario: Scenario,
        *,
        agent: str | AgentSpec,
        mode: str | None = None,
        seed_index: int = 0,
        seed: int | None = None,
        steps: int | None = None,
        overrides: Mapping[str, Any] | None = None,
    ) -> RunSpec:
        """Resolve defaults from ``scenario`` and check every value (``agent``: NAME[@PRESET],
        or a spec parsed already).

        A ``preset`` among ``overrides`` is the run's preset, as ``NAME@PRESET`` is; giving
        both with different names is an error (the run would be named after one and run the
        other).
        """
        spec = AgentSpec.parse(agent) if isinstance(agent, str) else agent
        needs = agent_entry(spec.name).needs
        if needs:  # a missing extra: exit 2 now (run, sweep, compare alike), not in a worker
            from cogarch.agents.deep.torchutil import require_rl

            require_rl(spec.name, needs)
        resolved = resolve_params(scenario, spec, overrides)  # fail now, not in a worker
        rest = dict(overrides or {})
        given = rest.get("preset")
        if "preset" in rest and isinstance(given, str):
            if spec.preset is not None and given != spec.preset:
                raise FieldError(
                    "set", f"preset={given} contradicts the agent {spec.label!r}: give the "
                    "preset once",
                )
            # A preset set by --set names the run as NAME@PRESET does (validated: a name).
            spec = AgentSpec(spec.name, rest.pop("preset"))
        return cls(
            scenario_name=scenario.name,
            scenario_hash=scenario_hash(scenario),
            agent_spec=spec,
            mode=scenario.environment.mode if mode is None else check_mode(mode),
            seed_index=seed_index,
            seed=scenario.seed if seed is None else check_seed(seed),
            steps=scenario.steps if steps is None else check_steps(steps),
            scenario=scenario.model_dump(mode="json"),
            overrides=tuple(sorted(rest.items())),
            resolved=resolved,
        )

    @classmethod
    def of_built_agent(
        cls,
        scenario: Scenario,
        agent: str,
        *,
        mode: str | None = None,
        seed: int | None = None,
        steps: int | None = None,
    ) -> RunSpec:
        """The spec of a run of an agent the caller built (its parameters are its own)."""
        return cls(
            scenario_name=scenario.name,
            scenario_hash=scenario_hash(scenario),
            agent_spec=AgentSpec(agent),
            mode=scenario.environment.mode if mode is None else check_mode(mode),
            seed_index=0,
            seed=scenario.seed if seed is None else check_seed(seed),
            steps=scenario.steps if steps is None else check_steps(steps),
            scenario=scenario.model_dump(mode="json"),
        )

    def world_scenario(self) -> Scenario:
        """The scenario rebuilt from the spec's data."""
        return Scenario.model_validate(self.scenario)

    def params(self, scenario: Scenario | None = None) -> AgentParams:
        """The agent's resolved parameters: those :meth:`build` kept, else resolved from
        ``scenario`` (the spec's own world, given to save rebuilding it)."""
        if self.resolved is not None:
            return self.resolved
        sc = self.world_scenario() if scenario is None else scenario
        return resolve_params(sc, self.agent_spec, dict(self.overrides))
