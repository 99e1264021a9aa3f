"""A reproduction as ``cogarch reproduce`` is asked for it (:class:`ReproduceRequest`) and as
checked (:class:`ReproducePlan`), like ``run``'s request (:mod:`cogarch.cli.runplan`).

:meth:`ReproduceRequest.check` applies the rules in one order before any run: seeds, steps,
base seed, levels, the RL agents, each stage's sizes and the contest's budget (the
:class:`~cogarch.paper.reproduce.Setup`), then what this machine must have (every agent,
matplotlib, Optuna, the storage's driver), the backend and the work folder. Errors are the
project's :class:`~cogarch.errors.UsageError` named as ``reproduce``'s options.

The request is also the one source of the command line that ``results.md`` prints
(:attr:`ReproducePlan.command`): the checked request is written back as flags, every field
whose value is not its default, so a field added to the request is in the line unless it is
one of :data:`NOT_IN_LINE` (how the reproduction runs, not what it reproduces).
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cogarch.cli.common import flag
from cogarch.cli.options import split_ints, split_names
from cogarch.cli.requests import BackendOptions
from cogarch.errors import UsageError
from cogarch.paper import reproduce as rp
from cogarch.paper.tuned import TuneBudget

if TYPE_CHECKING:
    from cogarch.experiments.backends import Backend
    from cogarch.world.rules import RuleTable

#: Fields the printed line leaves out: where and how the runs go (the backend, the Dask
#: cluster, the studies' storage and archives), where the tuned parameters are copied,
#: --fresh, --quiet.
NOT_IN_LINE = frozenset({"backend", "scheduler", "connect_timeout", "storage", "studies",
                         "tuned_params", "fresh", "quiet"})
#: Fields the line always writes, first (the rest follow in the fields' order when not the
#: default).
ALWAYS_IN_LINE = ("seeds", "workers")
_BUDGET = TuneBudget()


@dataclass(frozen=True, kw_only=True)
class ReproduceRequest(BackendOptions):
    """The options of ``cogarch reproduce`` by field name, unchecked: chain sizes as given
    (``6,10``, ``none``), None for the reproduction's default; after :meth:`check`, the
    request as the line writes it (:attr:`ReproducePlan.request`)."""

    workers: int = 2
    seeds: int = rp.DEFAULT_SEEDS
    work: Path = rp.DEFAULT_WORK
    docs: Path = rp.DEFAULT_DOCS
    base_seed: int = 0
    levels: str | None = None
    steps: int | None = None
    baseline: str | None = None
    rl_agents: str | None = None
    exact_levels: str | None = None
    surface_levels: str | None = None
    surface_intervals: str | None = None
    surface_seeds: str | None = None
    distractor_levels: str | None = None
    calibration_levels: str | None = None
    tune_levels: str | None = None
    tune_trials: int = _BUDGET.trials
    tune_seeds: int = _BUDGET.seeds
    deep_tune_levels: str | None = None
    deep_tune_trials: int = _BUDGET.deep_trials
    deep_tune_seeds: int = _BUDGET.deep_seeds
    tabular_tune_trials: int = _BUDGET.tabular_trials
    budgets: str | None = None
    experience: str | None = None
    experience_long_levels: str | None = None
    tuned_params: Path = Path("knowledge/tuned")
    storage: str | None = None
    studies: Path | None = None
    fresh: bool = False
    quiet: bool = False

    def check(self) -> ReproducePlan:
        """Every rule of the request, in order; the checked plan (raises UsageError)."""
        setup = self.setup()
        _check_installed(list(setup.rl_agents), _any_rules())
        from cogarch.experiments.plots import new_figure

        new_figure(width=1, height=1)  # matplotlib is needed: fail before the runs, not after
        try:
            import optuna  # noqa: F401  (the floors' search and the contest are studies)
        except ImportError:
            raise UsageError(
                "cogarch reproduce needs Optuna (the floors' search and the contest are tuning "
                "studies): pip install 'cogarch[tune]'"
            ) from None
        backend = self._storage_and_backend()
        if (self.work.exists() or self.work.is_symlink()) and not self.work.is_dir():
            raise UsageError(
                f"--work {self.work}: is not a folder (the sweep folder reproduce resumes)")
        return ReproducePlan(request=self.written(setup), setup=setup, backend=backend)

    def setup(self) -> rp.Setup:
        """What the flags ask to reproduce (their values checked; nothing else is)."""
        from cogarch.paper import budget as bc
        from cogarch.scenario.model import MAX_LEVELS, check_seed, check_seed_count, check_steps
        from cogarch.cli.tune_request import MAX_TRIALS

        check_seed_count(self.seeds)
        if self.steps is not None:
            check_steps(self.steps)
        check_seed(self.base_seed, field="base_seed")
        chosen = tuple(split_ints(self.levels, "--levels") or rp.LEVELS)
        if any(not 1 <= n <= MAX_LEVELS for n in chosen) or len(set(chosen)) != len(chosen):
            raise UsageError(
                f"--levels {self.levels}: expected distinct sizes from 1 to {MAX_LEVELS}")
        sizes = _Sizes(chosen)
        return rp.Setup(
            seeds=self.seeds, base_seed=self.base_seed, levels=chosen, steps=self.steps,
            rl_agents=self._rl_agents(),
            exact_levels=sizes.any(self.exact_levels, "--exact-levels", rp.EXACT, top=4),
            surface_levels=sizes.any(self.surface_levels, "--surface-levels",
                                     rp.SURFACE_LEVELS, top=MAX_LEVELS),
            surface_intervals=sizes.any(self.surface_intervals, "--surface-intervals",
                                        rp.SURFACE_INTERVALS, top=100_000, empty=False),
            surface_seeds=sizes.any(self.surface_seeds, "--surface-seeds", rp.SURFACE_SEEDS,
                                    top=2**62, low=0, empty=False),
            distractor_levels=sizes.any(self.distractor_levels, "--distractor-levels",
                                        rp.DISTRACTOR_LEVELS, top=MAX_LEVELS),
            calibration_levels=sizes.reproduced(self.calibration_levels, "--calibration-levels",
                                                rp.CALIBRATION_LEVELS),
            tune=self._budget(sizes),
            budgets=sizes.any(self.budgets, "--budgets", bc.BUDGETS, top=MAX_TRIALS),
            experience=sizes.any(self.experience, "--experience", bc.MULTIPLES, top=1_000),
            experience_long_levels=sizes.reproduced(
                self.experience_long_levels, "--experience-long-levels", bc.LONG_LEVELS),
        )

    def written(self, setup: rp.Setup) -> ReproduceRequest:
        """This request as the command line writes ``setup``: lists as checked (``6,10``,
        ``none``), the baseline first of ``rl_agents``, a value equal to the default as the
        default (so it is left out)."""
        default, tune = rp.Setup(), setup.tune
        pairs = {
            "levels": (setup.levels, default.levels),
            "exact_levels": (setup.exact_levels, default.exact_levels),
            "surface_levels": (setup.surface_levels, default.surface_levels),
            "surface_intervals": (setup.surface_intervals, default.surface_intervals),
            "surface_seeds": (setup.surface_seeds, default.surface_seeds),
            "distractor_levels": (setup.distractor_levels, default.distractor_levels),
            "calibration_levels": (setup.calibration_levels, default.calibration_levels),
            "tune_levels": (tune.levels, _BUDGET.levels),
            "deep_tune_levels": (tune.deep_levels, _BUDGET.deep_levels),
            "budgets": (setup.budgets, default.budgets),
            "experience": (setup.experience, default.experience),
            "experience_long_levels": (setup.experience_long_levels,
                                       default.experience_long_levels),
        }
        lists: dict[str, Any] = {
            name: None if got == was else ",".join(map(str, got)) or "none"
            for name, (got, was) in pairs.items()
        }
        agents = None if setup.rl_agents == default.rl_agents else ",".join(setup.rl_agents)
        return replace(self, baseline=None, rl_agents=agents, **lists)

    def command_line(self) -> str:
        """``cogarch reproduce`` with this request's flags: :data:`ALWAYS_IN_LINE`, then every
        other field not in :data:`NOT_IN_LINE` whose value is not its default."""
        words = [rp.COMMAND]
        by_name = {f.name: f for f in fields(self)}
        rest = [f for f in by_name.values() if f.name not in (*ALWAYS_IN_LINE, *NOT_IN_LINE)]
        for f in [*(by_name[name] for name in ALWAYS_IN_LINE), *rest]:
            value = getattr(self, f.name)
            if f.name not in ALWAYS_IN_LINE and value == f.default:
                continue
            words.append(flag(f.name) if value is True else
                         f"{flag(f.name)} {shlex.quote(str(value))}")
        return " ".join(words)

    def _rl_agents(self) -> tuple[str, ...]:
        """The RL agents (the baseline first), each a known agent other than ML."""
        from cogarch.agents import AgentSpec, agent_entry
        from cogarch.errors import FieldError

        names = split_names(self.rl_agents, "--rl-agents") or list(rp.RL_AGENTS)
        if self.baseline is not None:
            names = [self.baseline, *(n for n in names if n != self.baseline)]
        for name in dict.fromkeys((*names, "oracle", "random")):
            try:
                AgentSpec.parse(name)
            except FieldError as exc:
                raise UsageError(f"--rl-agents {name}: {exc}") from None
            agent_entry(name.split("@")[0])
            if name.split("@")[0] == "ml":
                which = "--baseline" if name == self.baseline else "--rl-agents"
                raise UsageError(f"{which} {name}: the RL agents must be other agents than ML")
        return tuple(dict.fromkeys(names))

    def _budget(self, sizes: _Sizes) -> TuneBudget:
        """The contest's budget from the flags (its sizes must be reproduced sizes)."""
        from cogarch.paper.tuned import DEEP_LEVELS, TUNE_LEVELS

        levels = sizes.reproduced(self.tune_levels, "--tune-levels", TUNE_LEVELS)
        _counts("--tune-trials", self.tune_trials, "--tune-seeds", self.tune_seeds)
        deep = sizes.reproduced(self.deep_tune_levels, "--deep-tune-levels", DEEP_LEVELS)
        _counts("--deep-tune-trials", self.deep_tune_trials, "--deep-tune-seeds",
                self.deep_tune_seeds)
        if self.tabular_tune_trials < 0:
            raise UsageError(f"--tabular-tune-trials {self.tabular_tune_trials}: a count of "
                             "trials is 0 (the common budget) or more")
        return TuneBudget(levels=levels, trials=self.tune_trials, seeds=self.tune_seeds,
                          deep_levels=deep, deep_trials=self.deep_tune_trials,
                          deep_seeds=self.deep_tune_seeds,
                          tabular_trials=self.tabular_tune_trials)

    def _storage_and_backend(self) -> Backend:
        """A Dask cluster's workers need ``--storage``; its dialect and driver are checked;
        the backend."""
        if self.backend == "dask" and self.scheduler is not None and self.storage is None:
            raise UsageError(
                "--backend dask --scheduler: the cluster's workers cannot reach the studies' "
                "study.db files under --work; give --storage URL (a database they all reach)"
            )
        if self.storage is not None:
            from cogarch.tuning.storage import parse_url

            parse_url(self.storage)  # an unknown dialect or a missing driver: before any run
        if self.studies is not None:
            if self.storage is not None:
                raise UsageError("--studies keeps the study.db files under --work as archives; "
                                 "with --storage the studies live in that database: give one")
            if self.fresh:
                raise UsageError("--fresh deletes the studies that --studies would rebuild: "
                                 "give one")
            if (self.studies.exists() or self.studies.is_symlink()) \
                    and not self.studies.is_dir():
                raise UsageError(f"--studies {self.studies}: is not a folder (the studies' "
                                 "archives go there)")
        return self.make_backend()


@dataclass(frozen=True)
class ReproducePlan:
    """A checked :class:`ReproduceRequest`: the request as the line writes it, the setup and
    the backend."""

    request: ReproduceRequest
    setup: rp.Setup
    backend: Backend

    @property
    def command(self) -> str:
        """The command line that reproduces this plan (what ``results.md`` prints)."""
        return self.request.command_line()


@dataclass(frozen=True)
class _Sizes:
    """Reads a stage's chain sizes (or other counts) from its flag; ``chosen`` are the sizes
    reproduced (``--levels``)."""

    chosen: tuple[int, ...]

    def any(self, value: str | None, flag: str, default: tuple[int, ...], *, top: int,
            low: int = 1, empty: bool = True) -> tuple[int, ...]:
        """Distinct integers from ``low`` to ``top`` (``none``: no entries, where allowed)."""
        if value is None:
            return default
        if value.strip().lower() == "none":
            if not empty:
                raise UsageError(f"{flag} none: at least one value is needed")
            return ()
        got = tuple(split_ints(value, flag) or ())
        if not got or any(not low <= n <= top for n in got) or len(set(got)) != len(got):
            raise UsageError(f"{flag} {value}: expected distinct integers from {low} to {top:,}")
        return got

    def reproduced(self, value: str | None, flag: str,
                   default: tuple[int, ...]) -> tuple[int, ...]:
        """Chain sizes of one stage: ``default`` unless given; given ones must be reproduced."""
        from cogarch.scenario.model import MAX_LEVELS

        got = self.any(value, flag, default, top=MAX_LEVELS)
        if value is not None and (outside := [n for n in got if n not in self.chosen]):
            raise UsageError(
                f"{flag} {value}: {', '.join(map(str, outside))} not among the sizes "
                f"reproduced (--levels {','.join(map(str, self.chosen))})"
            )
        return got


def _counts(flag: str, trials: int, flag2: str, seeds: int) -> None:
    """A stage's trials and tuning seeds within the limits."""
    from cogarch.cli.tune_request import MAX_TRIALS
    from cogarch.tuning.study import MAX_TUNING_SEEDS

    if not 1 <= trials <= MAX_TRIALS:
        raise UsageError(f"{flag} {trials}: expected 1 to {MAX_TRIALS:,}")
    if not 1 <= seeds <= MAX_TUNING_SEEDS:
        raise UsageError(f"{flag2} {seeds}: expected 1 to {MAX_TUNING_SEEDS}")


def _any_rules() -> RuleTable:
    """Any world's rules: the agents are only built, not run."""
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world import World

    return World(chain_scenario(2)).rules


def _check_installed(names: list[str], rules: RuleTable) -> None:
    """Fail before any run when an agent cannot be made here (dqn, ppo: torch and SB3 missing).

    Called after every flag is checked, so a bad flag is reported as itself; the suggested
    ``--rl-agents`` leaves out every agent that cannot run here, not only the first.
    """
    from cogarch.agents import make_agent

    missing: dict[str, UsageError] = {}
    for name in names:
        try:
            make_agent(name.split("@")[0], rules=rules)
        except UsageError as exc:
            missing[name] = exc
    if missing:
        first, why = next(iter(missing.items()))
        rest = ",".join(n for n in names if n not in missing) or "falcon"
        raise UsageError(
            f"--rl-agents {first}: cannot run here ({why}); install it or leave it out, "
            f"e.g. --rl-agents {rest}"
        )


__all__ = ["ALWAYS_IN_LINE", "NOT_IN_LINE", "ReproducePlan", "ReproduceRequest"]
