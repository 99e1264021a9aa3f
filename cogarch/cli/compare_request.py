"""A comparison as ``cogarch compare`` is asked for it (:class:`CompareRequest`) and as
checked (:class:`ComparePlan`), like ``run``'s request (:mod:`cogarch.cli.runplan`).

:meth:`CompareRequest.check` applies the rules in one order, before the scenario is read or
anything is run: the agents (each parsed once), mode, seeds and steps, the ``--set`` and
``--params`` values (:meth:`~cogarch.cli.requests.BatchOptions.overrides`), the plot file (and that
matplotlib is there to draw it), then the backend. Errors are the project's
:class:`~cogarch.errors.UsageError` named as ``compare``'s options.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.cli.common import flags
from cogarch.cli.options import split_names
from cogarch.cli.requests import BatchOptions

if TYPE_CHECKING:
    from cogarch.experiments.backends import Backend
    from cogarch.scenario.model import Mode

#: Seeds of a comparison when neither ``--seeds`` nor ``--seed-list`` is given.
DEFAULT_SEEDS = 5


@dataclass(frozen=True, kw_only=True)
class CompareRequest(BatchOptions):
    """The options of ``cogarch compare`` by field name, unchecked; ``agents`` as given
    (``NAME[@PRESET],...``, the first is the reference)."""

    agents: str = "ml,falcon"
    mode: str | None = None
    plot: Path | None = None

    def check(self) -> ComparePlan:
        """Every rule of the request, in order; the checked plan (raises UsageError)."""
        from cogarch.agents import AgentSpec
        from cogarch.files.paths import check_writable
        from cogarch.scenario.model import check_mode, check_steps

        names = split_names(self.agents, "--agents") or []
        with flags(agent="--agents"):
            plain = [AgentSpec.parse(name).name for name in names]
        mode = None if self.mode is None else check_mode(self.mode)
        seeds = self.seed_choice()
        if self.steps is not None:
            check_steps(self.steps)
        overrides = self.overrides(plain)
        if self.plot is not None:
            check_writable(self.plot, "plot")
            from cogarch.experiments.plots import new_figure

            new_figure(width=1, height=1)  # fail now, not after the runs, without matplotlib
        return ComparePlan(agents=tuple(names), mode=mode,
                           seeds=DEFAULT_SEEDS if seeds is None else seeds,
                           overrides=overrides, backend=self.make_backend())


@dataclass(frozen=True)
class ComparePlan:
    """A checked :class:`CompareRequest`: the agents as given, the mode (None: the
    scenario's), the seeds (a count or a list), each agent's parameter overrides, the
    backend."""

    agents: tuple[str, ...]
    mode: Mode | None
    seeds: int | list[int]
    overrides: Mapping[str, Mapping[str, Any]]
    backend: Backend

    @property
    def runs(self) -> int:
        """How many runs the comparison makes."""
        count = len(self.seeds) if isinstance(self.seeds, list) else self.seeds
        return len(self.agents) * count


__all__ = ["DEFAULT_SEEDS", "ComparePlan", "CompareRequest"]
