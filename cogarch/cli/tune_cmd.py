"""``cogarch tune AGENT SCENARIO``: an Optuna study of the agent's parameters on tuning seeds.

Writes ``DIR/study.db`` (the study; rerunning the command continues it, and
``optuna-dashboard sqlite:///DIR/study.db`` shows it) and ``DIR/best.yaml`` (the best
parameters, for ``--params``); see :mod:`cogarch.tuning.study` for seeds, objective and pruning.
With ``--storage URL`` the study lives in a shared Optuna RDB storage (PostgreSQL, MySQL,
SQLite) that several commands, on one machine or many, work at once; ``--backend dask`` runs
its trials on a Dask cluster.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from cogarch.cli import tables
from cogarch.cli.common import console, err_console
from cogarch.cli.app import command_app
from cogarch.cli.options import (
    BackendName,
    ConnectTimeout,
    ModeName,
    quiet_option,
    scheduler_option,
    seeds_option,
    steps_option,
    workers_option,
)
from cogarch.cli.tune_request import DEFAULT_SEEDS, DEFAULT_TRIALS, TuneRequest, study_place

if TYPE_CHECKING:
    from cogarch.cli.tune_request import TunePlan
    from cogarch.tuning.study import Best, TuneSetup

#: This module's command, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

#: ``tune``'s options, as parameter types.
Agent = Annotated[str, typer.Argument(
    help="Agent to tune: NAME or NAME@PRESET (e.g. dyna, ml@paper).")]
ScenarioName = Annotated[str, typer.Argument(
    help="Scenario file or built-in name (paper-6, ...).")]
Trials = Annotated[int, typer.Option(
    "--trials", metavar="N", help="The study's budget in trials' worth of runs (a completed "
    "trial counts 1, a pruned one the share of its runs it ran; counting those of an earlier, "
    "interrupted command and of other workers).")]
Steps = Annotated[int | None, steps_option(help="Steps per run (default: the file's).")]
Timeout = Annotated[float | None, typer.Option(
    "--timeout", metavar="SECONDS", help="Start no trial after this many seconds.")]
Seeds = Annotated[int, seeds_option(
    help="Tuning seeds per trial (seeds 1001, 1002, ...: never an evaluation seed).")]
Seed = Annotated[int, typer.Option(
    "--seed", help="Seed of the sampler (same seed, same study).")]
Out = Annotated[Path | None, typer.Option(
    "--out", "-o", metavar="DIR",
    help="Study folder: study.db and best.yaml (default: runs/tune-AGENT-SCENARIO).")]
Workers = Annotated[int, workers_option(
    help="Trials at once, each in a process of its own or a Dask task (more than 1: the study "
    "is no longer reproducible from --seed).")]
Storage = Annotated[str | None, typer.Option(
    "--storage", metavar="URL", help="An Optuna RDB storage holding the study, which several "
    "commands may work at once: postgresql://USER:PASSWORD@HOST/DB (the postgres extra), "
    "mysql+DRIVER://..., sqlite:///FILE (default: DIR/study.db).")]
Study = Annotated[str | None, typer.Option(
    "--study", metavar="NAME", help="The study's name in --storage (default: the folder's name).")]
Scheduler = Annotated[str | None, scheduler_option(
    help="Dask scheduler address (default: a local Dask cluster); needs --storage.")]
BestOnly = Annotated[bool, typer.Option(
    "--best-only", help="Run no trial: write DIR/best.yaml from the study as it is.")]
Quiet = Annotated[bool, quiet_option()]


@app.command()
def tune(
    agent: Agent,
    scenario: ScenarioName,
    mode: ModeName = None,
    trials: Trials = DEFAULT_TRIALS,
    steps: Steps = None,
    timeout: Timeout = None,
    seeds: Seeds = DEFAULT_SEEDS,
    seed: Seed = 0,
    out: Out = None,
    workers: Workers = 1,
    storage: Storage = None,
    study: Study = None,
    backend: BackendName = "local",
    scheduler: Scheduler = None,
    connect_timeout: ConnectTimeout = 10.0,
    best_only: BestOnly = False,
    quiet: Quiet = False,
) -> None:
    """Tune an agent's parameters on one scenario; rerun the same command to continue it."""
    run_tune_plan(TuneRequest(**locals()).check())  # every parameter is a field, by name


def run_tune_plan(plan: TunePlan) -> None:
    """Run (or, with ``best_only``, only read) the checked study; write and print its best."""
    from cogarch.tuning.study import write_best

    r, setup, folder = plan.request, plan.setup, plan.folder
    best = _run(setup, folder, trials=r.trials, timeout=r.timeout, workers=r.workers,
                quiet=r.quiet, storage=r.storage, study_name=r.study, backend=plan.backend,
                run=not r.best_only)
    if best is None:
        err_console.print(
            f"error: no trial of {plan.place} completed (all pruned or failed)",
            markup=False, highlight=False,
        )
        raise typer.Exit(1)
    write_best(setup, folder, best)
    if not r.quiet:
        console.print(best_table(setup, best))
        console.print(f"wrote {folder / 'best.yaml'} (the study: {plan.place})", highlight=False)
    else:
        console.print(f"best {best.value:.6f}: {_inline(best.overrides)}", highlight=False)


def _run(setup: TuneSetup, folder: Path, *, trials: int, timeout: float | None, workers: int,
         quiet: bool, storage: str | None, study_name: str | None, backend: Any,
         run: bool) -> Best | None:
    from cogarch.tuning.study import best_of, run_study

    try:
        with _progress(trials, f"tune {setup.agent} on {setup.scenario.name}", quiet=quiet) as (
            on_open, on_trial
        ):
            if getattr(backend, "name", None) == "dask":
                with backend:
                    study = run_study(setup, folder, trials=trials, timeout=timeout,
                                      workers=workers, storage=storage, study_name=study_name,
                                      dask_client=backend.client, run=run, on_open=on_open,
                                      on_trial=on_trial)
            else:
                study = run_study(setup, folder, trials=trials, timeout=timeout,
                                  workers=workers, storage=storage, study_name=study_name,
                                  run=run, on_open=on_open, on_trial=on_trial)
    except BaseException as exc:
        _say_stopped(exc, folder, storage, study_name)
        raise
    return best_of(study, trials)  # what a study of this budget found, whatever ran past it


def _say_stopped(exc: BaseException, folder: Path, storage: str | None,
                 study_name: str | None) -> None:
    """One line on stderr when a signal stops the study: what is kept, and how to go on."""
    import signal

    from cogarch.cli.main import stop_signal

    signum = stop_signal(exc)
    if signum is None:
        return
    name = signal.Signals(signum).name
    err_console.print(
        f"stopped by {name}: the trials that finished are kept in "
        f"{study_place(folder, storage, study_name)}; rerun the same command to continue the study",
        markup=False, highlight=False, soft_wrap=True,
    )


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
        f"{seeds}): best of {best.completed} completed trials is trial {best.number} "
        f"({best.pruned} pruned besides; {best.runs:.1f} trials' worth of runs used)",
    )
    for key, value in best.overrides.items():
        table.add_row(key, _fmt(value))
    table.add_row("mean tail pain", f"{best.value:.6f}")
    return table
