"""A sweep as ``cogarch sweep`` is asked for it (:class:`SweepRequest`) and as checked and
planned (:class:`SweepPlan`), like ``run``'s request (:mod:`cogarch.cli.runplan`).

:meth:`SweepRequest.check` applies the rules in one order before any run: the sweep file (when
given), the flags over it, the backend, the agents' ``--set`` and ``--params`` values
(:meth:`~cogarch.cli.requests.BatchOptions.overrides`), then every run planned. Errors are the
project's :class:`~cogarch.errors.UsageError` (or a scenario or sweep file's
:class:`~cogarch.errors.ScenarioError`), named as ``sweep``'s options.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.cli.options import split_ints, split_names
from cogarch.cli.requests import BatchOptions

if TYPE_CHECKING:
    from cogarch.experiments.backends import Backend
    from cogarch.experiments.sweepfile import SweepSpec
    from cogarch.run.spec import RunSpec


@dataclass(frozen=True, kw_only=True)
class SweepRequest(BatchOptions):
    """The options of ``cogarch sweep`` by field name, unchecked (lists as given, comma
    separated); what is None is the sweep file's, or the default."""

    spec_file: Path | None = None
    levels: str | None = None
    scenarios: str | None = None
    modes: str | None = None
    agents: str | None = None
    base_seed: int | None = None
    name: str | None = None
    out: Path | None = None

    def check(self) -> SweepPlan:
        """Every rule of the request, in order; the planned sweep (raises UsageError)."""
        from cogarch.agents import AgentSpec
        from cogarch.experiments.sweepfile import load_sweep, override, plan

        base = load_sweep(self.spec_file) if self.spec_file is not None else None
        spec = override(
            base,
            name=self.name,
            levels=split_ints(self.levels, "--levels"),
            scenarios=split_names(self.scenarios, "--scenarios"),
            modes=split_names(self.modes, "--modes"),
            agents=split_names(self.agents, "--agents"),
            seeds=self.seed_choice(),
            base_seed=self.base_seed,
            steps=self.steps,
        )
        backend = self.make_backend()
        plain = [AgentSpec.parse(a).name for a in spec.agents]
        overrides = self.overrides(plain)
        tasks = plan(
            spec,
            base_dir=self.spec_file.parent if self.spec_file is not None else None,
            overrides=overrides,
        )
        out_dir = self.out if self.out is not None else Path("runs") / spec.name
        return SweepPlan(spec=spec, tasks=tasks, backend=backend, out_dir=out_dir)


@dataclass(frozen=True)
class SweepPlan:
    """A checked :class:`SweepRequest`: the sweep (file and flags merged), every run of it,
    the backend and the output folder."""

    spec: SweepSpec
    tasks: list[RunSpec]
    backend: Backend
    out_dir: Path

    @property
    def title(self) -> str:
        """``sweep``, or ``sweep NAME`` for a named one (the progress bar's and table's)."""
        return "sweep" if self.spec.name == "sweep" else f"sweep {self.spec.name}"

    @property
    def manifest_specs(self) -> list[dict[str, Any]]:
        """The sweep as the manifest keeps it."""
        return [self.spec.model_dump(mode="json")]


__all__ = ["SweepPlan", "SweepRequest"]
