"""The ``cogarch reproduce`` command line that reproduces a checked setup.

It sits beside the command's option declarations (:mod:`cogarch.cli.reproduce_cmd`), so the
flags are named in the CLI alone: the reproduction itself (:mod:`cogarch.paper.reproduce`)
knows its setup, not how a command spells it, and is handed the line to print in
``results.md``. A flag is written only when its value is not the default, in the order of
``cogarch reproduce --help``; sizes are written as given after checking (``6,10``, ``none``).
"""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from cogarch.paper.reproduce import Setup


def _sizes(values: tuple[int, ...]) -> str:
    return ",".join(map(str, values)) or "none"


def command_line(
    setup: Setup, *, workers: int, work: Path | None = None, docs: Path | None = None
) -> str:
    """The command line that reproduces ``setup`` on ``workers`` workers, with the folders it
    used when they are not the defaults (``--work runs/reproduce``, ``--docs docs``)."""
    from cogarch.paper import reproduce as rp
    from cogarch.paper.tuned import TuneBudget

    default = rp.Setup()
    budget, tune = TuneBudget(), setup.tune
    flags = [f"--seeds {setup.seeds}", f"--workers {workers}"]
    if work is not None and Path(work) != rp.DEFAULT_WORK:
        flags.append(f"--work {shlex.quote(str(work))}")
    if docs is not None and Path(docs) != rp.DEFAULT_DOCS:
        flags.append(f"--docs {shlex.quote(str(docs))}")
    if setup.base_seed:
        flags.append(f"--base-seed {setup.base_seed}")
    if setup.levels != default.levels:
        flags.append("--levels " + ",".join(map(str, setup.levels)))
    if setup.steps is not None:
        flags.append(f"--steps {setup.steps}")
    if setup.rl_agents != default.rl_agents:
        flags.append("--rl-agents " + ",".join(setup.rl_agents))
    sized: list[tuple[str, tuple[int, ...], tuple[int, ...]]] = [
        ("--exact-levels", setup.exact_levels, default.exact_levels),
        ("--surface-levels", setup.surface_levels, default.surface_levels),
        ("--surface-intervals", setup.surface_intervals, default.surface_intervals),
        ("--surface-seeds", setup.surface_seeds, default.surface_seeds),
        ("--distractor-levels", setup.distractor_levels, default.distractor_levels),
        ("--calibration-levels", setup.calibration_levels, default.calibration_levels),
        ("--tune-levels", tune.levels, budget.levels),
    ]
    flags += [f"{flag} {_sizes(value)}" for flag, value, was in sized if value != was]
    for flag, count, was in (("--tune-trials", tune.trials, budget.trials),
                             ("--tune-seeds", tune.seeds, budget.seeds)):
        if count != was:
            flags.append(f"{flag} {count}")
    if tune.deep_levels != budget.deep_levels:
        flags.append(f"--deep-tune-levels {_sizes(tune.deep_levels)}")
    for flag, count, was in (("--deep-tune-trials", tune.deep_trials, budget.deep_trials),
                             ("--deep-tune-seeds", tune.deep_seeds, budget.deep_seeds)):
        if count != was:
            flags.append(f"{flag} {count}")
    curves: list[tuple[str, tuple[int, ...], tuple[int, ...]]] = [
        ("--budgets", setup.budgets, default.budgets),
        ("--experience", setup.experience, default.experience),
        ("--experience-long-levels", setup.experience_long_levels,
         default.experience_long_levels),
    ]
    flags += [f"{flag} {_sizes(value)}" for flag, value, was in curves if value != was]
    return f"{rp.COMMAND} " + " ".join(flags)


__all__ = ["command_line"]
