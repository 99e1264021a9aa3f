"""A study as ``cogarch tune`` is asked for it (:class:`TuneRequest`) and as checked
(:class:`TunePlan`), like ``run``'s request (:mod:`cogarch.cli.runplan`).

:meth:`TuneRequest.check` applies the rules in one order before anything is written: Optuna
installed, the agent, the budget (trials, workers, timeout, seeds, the sampler's seed, steps),
the scenario (read once; its warnings printed), the search space, the study folder, the
storage and study name, then the backend. Errors are the project's
:class:`~cogarch.errors.UsageError` named as ``tune``'s options.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from cogarch.cli.common import flags
from cogarch.cli.requests import BackendOptions
from cogarch.errors import UsageError

if TYPE_CHECKING:
    from cogarch.agents import AgentSpec
    from cogarch.experiments.backends import Backend
    from cogarch.tuning.study import TuneSetup

#: Trials when --trials is not given.
DEFAULT_TRIALS = 20
#: Tuning seeds when --seeds is not given (as many as the floors' search of scarce uses).
DEFAULT_SEEDS = 3
#: Most trials one command may ask for.
MAX_TRIALS = 10_000
#: Most worker processes.
MAX_WORKERS = 256


@dataclass(frozen=True, kw_only=True)
class TuneRequest(BackendOptions):
    """The options of ``cogarch tune`` by field name, unchecked: ``agent`` as given
    (``NAME[@PRESET]``), ``scenario`` a file or a built-in name; None is the scenario's (mode,
    steps) or the default (the folder ``runs/tune-AGENT-SCENARIO``, the folder's study)."""

    agent: str
    scenario: str
    mode: str | None = None
    trials: int = DEFAULT_TRIALS
    steps: int | None = None
    timeout: float | None = None
    seeds: int = DEFAULT_SEEDS
    seed: int = 0
    out: Path | None = None
    workers: int = 1
    storage: str | None = None
    study: str | None = None
    best_only: bool = False
    quiet: bool = False

    def check(self) -> TunePlan:
        """Every rule of the request, in order; the checked plan (raises UsageError)."""
        from cogarch.agents import AgentSpec

        try:
            import optuna  # noqa: F401
        except ImportError:
            raise UsageError("cogarch tune needs Optuna: pip install 'cogarch[tune]'") from None
        with flags(agent="AGENT"):
            spec = AgentSpec.parse(self.agent)
        seeds = self._budget()
        setup = self._setup(spec, seeds)
        folder = self.out if self.out is not None else (
            Path("runs") / f"tune-{spec.label}-{setup.scenario.name}")
        if os.path.lexists(folder) and not folder.is_dir():
            raise UsageError(f"--out {folder}: not a folder")
        backend = self._storage_and_backend()
        from cogarch.files.paths import check_writable

        check_writable(folder / "best.yaml" if folder.exists() else folder)
        return TunePlan(request=self, setup=setup, folder=folder, backend=backend)

    def _budget(self) -> tuple[int, ...]:
        """Trials, workers, timeout, the sampler's seed and steps checked; the tuning seeds."""
        from cogarch.scenario.model import check_seed, check_steps
        from cogarch.tuning.study import tuning_seeds

        if not 1 <= self.trials <= MAX_TRIALS:
            raise UsageError(f"--trials {self.trials}: expected 1 to {MAX_TRIALS:,}")
        if not 1 <= self.workers <= MAX_WORKERS:
            raise UsageError(f"--workers {self.workers}: expected 1 to {MAX_WORKERS}")
        if self.timeout is not None and not self.timeout > 0:
            raise UsageError(f"--timeout {self.timeout:g}: expected a positive number of seconds")
        seeds = tuple(tuning_seeds(self.seeds))
        check_seed(self.seed)
        if self.steps is not None:
            check_steps(self.steps)
        return seeds

    def _setup(self, spec: AgentSpec, seeds: tuple[int, ...]) -> TuneSetup:
        """The study on the scenario (read once, its warnings printed); its search space
        checked (an empty one is an error before anything is written)."""
        from cogarch.cli.common import agent_models, warn_scenario
        from cogarch.scenario.builtin import resolve_loaded
        from cogarch.scenario.model import check_mode
        from cogarch.text import escape_controls
        from cogarch.tuning.study import TuneSetup

        loaded = resolve_loaded(self.scenario, agent_models=agent_models)
        sc = loaded.scenario
        warn_scenario(loaded, escape_controls(self.scenario))
        setup = TuneSetup(
            agent=spec.label,
            scenario=sc,
            mode=sc.environment.mode if self.mode is None else check_mode(self.mode),
            steps=sc.steps if self.steps is None else self.steps,
            seeds=seeds,
            seed=self.seed,
        )
        setup.space()
        return setup

    def _storage_and_backend(self) -> Backend:
        """``--study`` needs ``--storage``, a Dask cluster's workers need it too; the storage
        URL's dialect and driver are checked; the backend."""
        if self.study is not None and self.storage is None:
            raise UsageError("--study names a study in --storage: give --storage URL too")
        if self.study is not None and not self.study.strip():
            raise UsageError("--study: empty name")
        if self.backend == "dask" and self.scheduler is not None and self.storage is None:
            raise UsageError(
                "--backend dask --scheduler: the cluster's workers cannot reach this folder's "
                "study.db; give --storage URL (a database they all reach)"
            )
        backend = self.make_backend()
        if self.storage is not None:
            from cogarch.tuning.storage import parse_url

            parse_url(self.storage)  # an unknown dialect or a missing driver: before anything
        return backend


@dataclass(frozen=True)
class TunePlan:
    """A checked :class:`TuneRequest`: the study's setup, its folder and the backend."""

    request: TuneRequest
    setup: TuneSetup
    folder: Path
    backend: Backend

    @property
    def place(self) -> str:
        """The study's database as messages name it (a URL's password masked)."""
        return study_place(self.folder, self.request.storage, self.request.study)


def study_place(folder: Path, storage: str | None, study: str | None) -> str:
    """The database of the study in ``folder`` (or ``study`` in ``storage``) as messages name
    it, a URL's password masked."""
    from cogarch.tuning.storage import StudyPlace

    if storage is None:
        return StudyPlace(folder).shown()
    return StudyPlace(folder, storage, study or folder.name).shown()


__all__ = ["DEFAULT_SEEDS", "DEFAULT_TRIALS", "MAX_TRIALS", "MAX_WORKERS", "TunePlan",
           "TuneRequest", "study_place"]
