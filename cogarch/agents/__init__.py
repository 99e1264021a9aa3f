"""Agent registry: every agent the CLI and the runner can build, by name.

Entries name their module lazily, so ``cogarch validate`` does not import numpy-heavy learners
it does not need. Each entry has a parameter model (pydantic, unknown keys forbidden); a
scenario's ``agents.NAME`` block is validated against it when the scenario is loaded with
``agent_models=parameter_models`` (:data:`PARAMETER_MODELS`).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from cogarch.agents import custom
from cogarch.agents.base import (
    Agent,
    AgentParams,
    Capabilities,
    GraphAgent,
    NoParams,
    WarmStartable,
    capabilities,
)
from cogarch.errors import FieldError
from cogarch.world import RuleTable


@dataclass(frozen=True)
class AgentEntry:
    name: str
    summary: str
    module: str
    cls: str
    params: str
    #: Modules of an extra the agent needs (checked up front: sweeps fail before any worker).
    needs: tuple[str, ...] = ()

    def classes(self) -> tuple[type, type[AgentParams]]:
        if custom.is_path(self.name):  # an agent of one's own: package.module:Class
            cls, params, _ = custom.load(self.name)
            return cls, params
        mod = importlib.import_module(self.module)
        return getattr(mod, self.cls), getattr(mod, self.params)


AGENTS: dict[str, AgentEntry] = {
    e.name: e
    for e in [
        AgentEntry("random", "uniform over visible pairs (the ceiling)", "cogarch.agents.random",
                   "RandomAgent", "NoParams"),
        AgentEntry("oracle", "reads the rules, plans backward", "cogarch.agents.oracle",
                   "OracleAgent", "OracleParams"),
        AgentEntry("falcon", "TD-FALCON: fusion ART with bounded Q-learning (the RL baseline)",
                   "cogarch.agents.falcon", "TDFalconAgent", "FalconParams"),
        AgentEntry("q", "tabular Q-learning over discretised availabilities and pains",
                   "cogarch.agents.qlearning", "QLearningAgent", "QParams"),
        AgentEntry("dyna", "Dyna-Q with prioritized sweeping on q's discretised state",
                   "cogarch.agents.dyna", "DynaAgent", "DynaParams"),
        AgentEntry("ml", "motivated learning: pains, abstract goals, backward planning",
                   "cogarch.agents.ml", "MLAgent", "MLParams"),
        AgentEntry("dqn", "DQN (Stable-Baselines3), masked to visible pairs; extra rl",
                   "cogarch.agents.deep.dqn", "DQNAgent", "DQNParams",
                   needs=("torch", "stable_baselines3")),
        AgentEntry("ppo", "maskable PPO (sb3-contrib); extra rl",
                   "cogarch.agents.deep.ppo", "PPOAgent", "PPOParams",
                   needs=("torch", "stable_baselines3", "sb3_contrib")),
    ]
}


class _ParameterModels(Mapping[str, type[AgentParams]]):
    """Every registered agent's parameter model by name, its module imported when looked up."""

    def __getitem__(self, name: str) -> type[AgentParams]:
        return AGENTS[name].classes()[1]

    def __iter__(self) -> Iterator[str]:
        return iter(AGENTS)

    def __len__(self) -> int:
        return len(AGENTS)


#: What a scenario's ``agents.NAME`` blocks are checked against (the scenario layer, below the
#: agents, takes it as ``agent_models``).
PARAMETER_MODELS: Mapping[str, type[AgentParams]] = _ParameterModels()


def parameter_models() -> Mapping[str, type[AgentParams]]:
    """:data:`PARAMETER_MODELS`, as the scenario loaders' ``agent_models`` argument."""
    return PARAMETER_MODELS


def agent_entry(name: str) -> AgentEntry:
    """The registry entry of agent ``name`` (a :class:`FieldError` naming ``agent`` if unknown);
    ``package.module:Class`` names an agent of one's own (:mod:`cogarch.agents.custom`)."""
    if custom.is_path(name):
        cls, _, _ = custom.load(name)
        module, _, class_name = name.partition(":")
        summary = (cls.__doc__ or "").strip().split("\n")[0]
        return AgentEntry(name, summary, module, class_name, "")
    try:
        return AGENTS[name]
    except KeyError:
        known = ", ".join(sorted(AGENTS))
        raise FieldError(
            "agent",
            f"unknown agent {name!r} ({_did_you_mean(name)}known: {known}; "
            "or package.module:Class)",
        ) from None


def _did_you_mean(name: str) -> str:
    """``"did you mean 'falcon'? "`` for a close registry name (a typo), else ``""``."""
    import difflib

    close = difflib.get_close_matches(name, list(AGENTS), n=1, cutoff=0.6)
    return f"did you mean {close[0]!r}? " if close else ""


@dataclass(frozen=True)
class AgentSpec:
    """An agent as commands and sweep files name it: ``NAME`` or ``NAME@PRESET``.

    ``NAME@PRESET`` is agent NAME with its parameter ``preset`` set to PRESET.
    """

    name: str
    preset: str | None = None

    @classmethod
    def parse(cls, text: str) -> AgentSpec:
        """``"ml"`` or ``"ml@paper"``; an unknown agent or one without presets is an error."""
        name, at, preset = text.partition("@")
        if at and not preset:
            raise FieldError("agent", f"{text!r}: expected NAME or NAME@PRESET")
        spec = cls(name, preset or None)
        _, params_cls = agent_entry(name).classes()
        if spec.preset is not None and "preset" not in params_cls.model_fields:
            raise FieldError(
                "agent", f"{text!r}: agent {name!r} has no presets (no parameter 'preset')"
            )
        return spec

    @property
    def label(self) -> str:
        """How runs of this spec are named in records and tables: ``ml`` or ``ml@paper``."""
        return self.name if self.preset is None else f"{self.name}@{self.preset}"

    def overrides(self) -> dict[str, Any]:
        """The parameter values the spec itself sets (``{"preset": PRESET}`` or nothing)."""
        return {} if self.preset is None else {"preset": self.preset}


def agent_params(name: str, values: Mapping[str, Any] | None = None) -> AgentParams:
    """Validate ``values`` against agent ``name``'s parameters (raises pydantic's error)."""
    _, params_cls = agent_entry(name).classes()
    return params_cls.model_validate(dict(values or {}))


def make_agent(name: str, *, params: AgentParams | None = None, rules: RuleTable) -> Agent:
    """Build agent ``name``. ``rules`` is passed on only to privileged agents (the oracle)."""
    cls, params_cls = agent_entry(name).classes()
    p = params if params is not None else params_cls()
    if custom.is_path(name):  # a class of one's own: held to the protocol
        takes_params = custom.load(name)[2]
        return custom.GuardedAgent.build(
            (lambda: cls(p)) if takes_params else cls, name
        )
    return cls(p, rules=rules) if capabilities(cls).privileged else cls(p)


__all__ = [
    "AGENTS",
    "PARAMETER_MODELS",
    "Agent",
    "AgentEntry",
    "AgentParams",
    "AgentSpec",
    "Capabilities",
    "GraphAgent",
    "NoParams",
    "agent_entry",
    "WarmStartable",
    "agent_params",
    "capabilities",
    "make_agent",
    "parameter_models",
]
