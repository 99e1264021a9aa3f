"""``cogarch tune AGENT SCENARIO``: an Optuna study of the agent's parameters on tuning seeds.

Writes ``DIR/study.db`` (the study; rerunning the command continues it, and
``optuna-dashboard sqlite:///DIR/study.db`` shows it) and ``DIR/best.yaml`` (the best
parameters, for ``--params``); see :mod:`cogarch.tuning.study` for seeds, objective and pruning.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from cogarch.cli import tables
from cogarch.cli.common import console, err_console, flags
from cogarch.cli.app import command_app
from cogarch.cli.options import (
    mode_option,
    quiet_option,
    seeds_option,
    steps_option,
    workers_option,
)
from cogarch.errors import UsageError

if TYPE_CHECKING:
    from cogarch.tuning.study import Best, TuneSetup

#: This module's command, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

#: Trials when --trials is not given.
DEFAULT_TRIALS = 20
#: Tuning seeds when --seeds is not given (as many as the floors' search of scarce uses).
DEFAULT_SEEDS = 3
#: Most trials one command may ask for.
MAX_TRIALS = 10_000
#: Most worker processes.
MAX_WORKERS = 256


@app.command()
def tune(
    agent: str = typer.Argument(
        ..., help="Agent to tune: NAME or NAME@PRESET (e.g. dyna, ml@paper)."
    ),
    scenario: str = typer.Argument(..., help="Scenario file or built-in name (paper-6, ...)."),
    mode: str | None = mode_option(),
    trials: int = typer.Option(
        DEFAULT_TRIALS, "--trials", metavar="N",
        help="Trials in the study in all (completed or pruned, counting those of an earlier, "
        "interrupted command).",
    ),
    steps: int | None = steps_option(help="Steps per run (default: the file's)."),
    timeout: float | None = typer.Option(
        None, "--timeout", metavar="SECONDS", help="Start no trial after this many seconds."
    ),
    seeds: int = seeds_option(
        DEFAULT_SEEDS, help="Tuning seeds per trial (seeds 1001, 1002, ...: never an "
        "evaluation seed)."
    ),
    seed: int = typer.Option(0, "--seed", help="Seed of the sampler (same seed, same study)."),
    out: Path | None = typer.Option(
        None, "--out", "-o", metavar="DIR", help="Study folder: study.db and best.yaml (default: "
        "runs/tune-AGENT-SCENARIO)."
    ),
    workers: int = workers_option(
        1, help="Trials at once, each in a process of its own (more than 1: the study is no "
        "longer reproducible from --seed).",
    ),
    quiet: bool = quiet_option(),
) -> None:
    """Tune an agent's parameters on one scenario; rerun the same command to continue it."""
    from cogarch.agents import AgentSpec
    from cogarch.cli.common import agent_models, warn_scenario
    from cogarch.files.paths import check_writable
    from cogarch.scenario.builtin import resolve_loaded
    from cogarch.scenario.model import check_mode, check_seed, check_steps
    from cogarch.text import escape_controls

    from cogarch.tuning.study import TuneSetup, tuning_seeds, write_best

    try:
        import optuna  # noqa: F401
    except ImportError:
        raise UsageError("cogarch tune needs Optuna: pip install 'cogarch[tune]'") from None
    with flags(agent="AGENT"):
        spec = AgentSpec.parse(agent)
    if not 1 <= trials <= MAX_TRIALS:
        raise UsageError(f"--trials {trials}: expected 1 to {MAX_TRIALS:,}")
    if not 1 <= workers <= MAX_WORKERS:
        raise UsageError(f"--workers {workers}: expected 1 to {MAX_WORKERS}")
    if timeout is not None and not timeout > 0:
        raise UsageError(f"--timeout {timeout:g}: expected a positive number of seconds")
    seed_list = tuning_seeds(seeds)
    check_seed(seed)
    if steps is not None:
        check_steps(steps)
    loaded = resolve_loaded(scenario, agent_models=agent_models)
    sc = loaded.scenario
    warn_scenario(loaded, escape_controls(scenario))
    setup = TuneSetup(
        agent=spec.label,
        scenario=sc,
        mode=sc.environment.mode if mode is None else check_mode(mode),
        steps=sc.steps if steps is None else steps,
        seeds=tuple(seed_list),
        seed=seed,
    )
    setup.space()  # an empty space is an error before anything is written
    folder = out if out is not None else Path("runs") / f"tune-{spec.label}-{sc.name}"
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--out {folder}: not a folder")
    check_writable(folder / "best.yaml" if folder.exists() else folder)
    best = _run(setup, folder, trials=trials, timeout=timeout, workers=workers, quiet=quiet)
    if best is None:
        err_console.print(
            f"error: no trial of {folder / 'study.db'} completed (all pruned or failed)",
            markup=False, highlight=False,
        )
        raise typer.Exit(1)
    write_best(setup, folder, best)
    if not quiet:
        console.print(best_table(setup, best))
        console.print(f"wrote {folder / 'best.yaml'} and {folder / 'study.db'}", highlight=False)
    else:
        console.print(f"best {best.value:.6f}: {_inline(best.overrides)}", highlight=False)


def _run(setup: TuneSetup, folder: Path, *, trials: int, timeout: float | None, workers: int,
         quiet: bool) -> Best | None:
    from cogarch.tuning.study import best_of, run_study

    with _progress(trials, f"tune {setup.agent} on {setup.scenario.name}", quiet=quiet) as (
        on_open, on_trial
    ):
        study = run_study(setup, folder, trials=trials, timeout=timeout, workers=workers,
                          on_open=on_open, on_trial=on_trial)
    return best_of(study)


@contextmanager
def _progress(total: int, what: str, *, quiet: bool) -> Iterator[tuple[Callable[..., None],
                                                                        Callable[..., None]]]:
    """A rich progress bar over trials (on a terminal, unless quiet): (on_open, on_trial)."""
    from cogarch.tuning.study import finished

    if quiet or not err_console.is_terminal:
        yield (lambda study: None), (lambda study, trial: None)
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn
    from rich.progress import TimeElapsedColumn, TimeRemainingColumn

    with Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
        TimeElapsedColumn(), TimeRemainingColumn(), TextColumn("{task.fields[last]}"),
        console=err_console, transient=False,
    ) as bar:
        job = bar.add_task(what, total=total, last="")

        def on_open(study: Any) -> None:
            done = finished(study)
            bar.update(job, completed=done, last=f"{done} already done" if done else "")

        def on_trial(study: Any, trial: Any) -> None:
            state = trial.state.name.lower()
            try:
                best = f"best {study.best_value:.4f}"
            except ValueError:
                best = "no trial completed yet"
            bar.update(job, completed=finished(study), last=f"trial {trial.number} {state}, {best}")

        yield on_open, on_trial


def _inline(values: dict[str, Any]) -> str:
    return ", ".join(f"{k}={_fmt(v)}" for k, v in values.items())


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_fmt(v) for v in value) + "]"
    return "null" if value is None else str(value)


def best_table(setup: TuneSetup, best: Best) -> Any:
    """The best trial's parameters and value."""
    seeds = (f"seed {setup.seeds[0]}" if len(setup.seeds) == 1
             else f"seeds {setup.seeds[0]}-{setup.seeds[-1]}")
    table = tables.table(
        "parameter", "value",
        title=f"{setup.agent} on {setup.scenario.name} ({setup.mode}, {setup.steps:,} steps, "
        f"{seeds}): best of {best.finished} trials ({best.pruned} pruned) is trial "
        f"{best.number}",
    )
    for key, value in best.overrides.items():
        table.add_row(key, _fmt(value))
    table.add_row("mean tail pain", f"{best.value:.6f}")
    return table
