"""Several agents x seeds on one scenario: the runs, and what to show of them.

The first agent is the reference: ratio curves and tail ratios are every other agent's pain
over the first one's, paired by seed (with ``--agents ml,falcon`` that is the paper's RL/ML).
Runs go through the sweep machinery, so a comparison with an output folder resumes like a sweep.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cogarch.agents import AgentSpec
from cogarch.run.record import Record
from cogarch.errors import FieldError
from cogarch.experiments import aggregate
from cogarch.experiments.aggregate import AgentSummary, Band
from cogarch.experiments.backends import Backend, SerialBackend
from cogarch.experiments.sweep import OnNote, OnResult, run_sweep
from cogarch.experiments.tasks import derive_seeds
from cogarch.run.spec import RunSpec
from cogarch.scenario.model import Mode, Scenario


@dataclass(frozen=True)
class Comparison:
    """The records of every agent on one scenario and mode, in seed order."""

    scenario: str
    mode: Mode
    agents: tuple[str, ...]
    records: dict[str, list[Record]]

    @property
    def reference(self) -> str:
        return self.agents[0]

    def summaries(self) -> list[AgentSummary]:
        return [aggregate.summarize(a, self.records[a]) for a in self.agents]

    def bands(self) -> dict[str, Band]:
        return {a: aggregate.pain_band(self.records[a]) for a in self.agents}

    def ratio_bands(self) -> dict[str, Band]:
        """Each other agent's pain over the reference's: ``{agent: band}``."""
        ref = self.records[self.reference]
        return {a: aggregate.ratio_band(self.records[a], ref) for a in self.agents[1:]}

    def tail_ratios(self) -> dict[str, list[float]]:
        ref = self.records[self.reference]
        return {a: aggregate.tail_ratios(self.records[a], ref) for a in self.agents[1:]}


def plan_comparison(
    scenario: Scenario,
    *,
    agents: Sequence[str],
    seeds: Sequence[int],
    mode: Mode | None = None,
    steps: int | None = None,
    overrides: Mapping[str, Mapping[str, Any]] | None = None,
) -> list[RunSpec]:
    """One task per agent and seed; seed ``i`` is shared by every agent (paired runs)."""
    if not agents:
        raise FieldError("agents", "give at least one agent")
    if len(set(agents)) != len(agents):
        raise FieldError("agents", "an agent is listed twice")
    if not seeds:
        raise FieldError("seeds", "need at least one seed")
    return [
        RunSpec.build(
            scenario,
            agent=a,
            mode=mode,
            seed_index=i,
            seed=s,
            steps=steps,
            overrides=(overrides or {}).get(AgentSpec.parse(a).name),
        )
        for a in agents
        for i, s in enumerate(seeds)
    ]


def compare(
    scenario: Scenario,
    *,
    agents: Sequence[str],
    seeds: int | Sequence[int],
    base_seed: int = 0,
    mode: Mode | None = None,
    steps: int | None = None,
    backend: Backend | None = None,
    out_dir: Path | None = None,
    on_result: OnResult | None = None,
    on_note: OnNote | None = None,
    overrides: Mapping[str, Mapping[str, Any]] | None = None,
) -> Comparison:
    """Run every agent on ``scenario`` for each seed and gather the records.

    ``seeds`` is a count (derived from ``base_seed`` with SeedSequence) or explicit seeds;
    ``overrides`` maps an agent name to parameter values set for its runs.
    """
    seed_list = derive_seeds(base_seed, seeds) if isinstance(seeds, int) else list(seeds)
    tasks = plan_comparison(
        scenario, agents=agents, seeds=seed_list, mode=mode, steps=steps, overrides=overrides
    )
    spec: dict[str, Any] = {
        "kind": "compare",
        "scenario": scenario.name,
        "agents": list(agents),
        "seeds": seed_list,
        "mode": tasks[0].mode,
        "steps": tasks[0].steps,
    }
    given = {a: dict(v) for a, v in (overrides or {}).items() if v}
    if given:  # plain comparisons keep the manifest they always had
        spec["overrides"] = given
    outcome = run_sweep(
        tasks,
        backend=backend or SerialBackend(),
        out_dir=out_dir,
        specs=[spec],
        on_result=on_result,
        on_note=on_note,
    )
    # Group by the plan, not by the records' agent field: a preset set with --set names the
    # runs NAME@PRESET, and the table must still find them (and say which preset ran).
    n = len(seed_list)
    labels = [tasks[k * n].label for k in range(len(agents))]  # distinct: run_sweep refuses
    records = {
        label: sorted(outcome.records[k * n:(k + 1) * n], key=lambda r: r["seed_index"])
        for k, label in enumerate(labels)
    }
    return Comparison(scenario.name, tasks[0].mode, tuple(labels), records)
