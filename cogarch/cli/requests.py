"""The option fields several commands' requests share, declared once.

:class:`BackendOptions` are where the runs go (``--workers``, ``--backend``, ``--scheduler``,
``--connect-timeout``: ``compare``, ``sweep``, ``tune``, ``reproduce``); :class:`BatchOptions`
add what a batch of runs takes from its flags (``--seeds``/``--seed-list``, ``--steps``, the
agents' ``--set`` and ``--params`` values: ``compare`` and ``sweep``). A command's request
adds its own fields and one ``check``; the fields are named as the command's parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.cli.options import backend_from_flags, seeds_from_flags

if TYPE_CHECKING:
    from cogarch.experiments.backends import Backend


@dataclass(frozen=True, kw_only=True)
class BackendOptions:
    """Where the runs go: ``workers`` processes (None: the CPU count) of the ``local`` pool,
    or a Dask cluster (``scheduler``, None: a local one) reached within ``connect_timeout``."""

    workers: int | None = None
    backend: str = "local"
    scheduler: str | None = None
    connect_timeout: float = 10.0

    def make_backend(self) -> Backend:
        """The checked backend (a bad value is a UsageError naming its flag)."""
        made: Backend = backend_from_flags(self.backend, self.workers, self.scheduler,
                                           self.connect_timeout)
        return made


@dataclass(frozen=True, kw_only=True)
class BatchOptions(BackendOptions):
    """A batch of runs: its seeds (a count or a list, not both), steps (None: each
    scenario's), the ``--set`` items and ``--params`` files of its agents."""

    seeds: int | None = None
    seed_list: str | None = None
    steps: int | None = None
    sets: Sequence[str] = ()
    params_files: Sequence[Path] | None = None

    def seed_choice(self) -> int | list[int] | None:
        """``--seeds`` or ``--seed-list``, checked (None when neither is given)."""
        return seeds_from_flags(self.seeds, self.seed_list)

    def overrides(self, agents: Sequence[str]) -> dict[str, dict[str, Any]]:
        """Per agent (plain names): the ``--params`` values, then ``--set`` over them."""
        from cogarch.run.overrides import agent_overrides

        return agent_overrides(sets=self.sets, files=self.params_files, agents=agents)


__all__ = ["BackendOptions", "BatchOptions"]
