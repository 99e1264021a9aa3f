"""``cogarch tune AGENT SCENARIO``: an Optuna study of the agent's parameters on tuning seeds.

Writes ``DIR/study.db`` (the study; rerunning the command continues it, and
``optuna-dashboard sqlite:///DIR/study.db`` shows it) and ``DIR/best.yaml`` (the best
parameters, for ``--params``); see :mod:`cogarch.tuning.study` for seeds, objective and pruning.
With ``--storage URL`` the study lives in a shared Optuna RDB storage (PostgreSQL, MySQL,
SQLite) that several commands, on one machine or many, work at once; ``--backend dask`` runs
its trials on a Dask cluster.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from cogarch.cli import tables
from cogarch.cli.common import console, err_console, flags
from cogarch.cli.app import command_app
from cogarch.cli.options import (
    backend_from_flags,
    backend_option,
    connect_timeout_option,
    mode_option,
    scheduler_option,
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
        help="Completed trials in the study in all (counting those of an earlier, interrupted "
        "command and of other workers; pruned trials are not counted).",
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
        1, help="Trials at once, each in a process of its own or a Dask task (more than 1: "
        "the study is no longer reproducible from --seed).",
    ),
    storage: str | None = typer.Option(
        None, "--storage", metavar="URL", help="An Optuna RDB storage holding the study, which "
        "several commands may work at once: postgresql://USER:PASSWORD@HOST/DB (the postgres "
        "extra), mysql+DRIVER://..., sqlite:///FILE (default: DIR/study.db).",
    ),
    study: str | None = typer.Option(
        None, "--study", metavar="NAME", help="The study's name in --storage (default: the "
        "folder's name)."
    ),
    backend: str = backend_option(),
    scheduler: str | None = scheduler_option(
        help="Dask scheduler address (default: a local Dask cluster); needs --storage."
    ),
    connect_timeout: float = connect_timeout_option(),
    best_only: bool = typer.Option(
        False, "--best-only", help="Run no trial: write DIR/best.yaml from the study as it is."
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
    if os.path.lexists(folder) and not folder.is_dir():
        raise UsageError(f"--out {folder}: not a folder")
    if study is not None and storage is None:
        raise UsageError("--study names a study in --storage: give --storage URL too")
    if study is not None and not study.strip():
        raise UsageError("--study: empty name")
    if backend == "dask" and scheduler is not None and storage is None:
        raise UsageError(
            "--backend dask --scheduler: the cluster's workers cannot reach this folder's "
            "study.db; give --storage URL (a database they all reach)"
        )
    be = backend_from_flags(backend, workers, scheduler, connect_timeout)
    if storage is not None:
        from cogarch.tuning.storage import parse_url

        parse_url(storage)  # an unknown dialect or a missing driver: before anything is made
    check_writable(folder / "best.yaml" if folder.exists() else folder)
    place = _place(folder, storage, study)
    best = _run(setup, folder, trials=trials, timeout=timeout, workers=workers, quiet=quiet,
                storage=storage, study_name=study, backend=be, run=not best_only)
    if best is None:
        err_console.print(
            f"error: no trial of {place} completed (all pruned or failed)",
            markup=False, highlight=False,
        )
        raise typer.Exit(1)
    write_best(setup, folder, best)
    if not quiet:
        console.print(best_table(setup, best))
        console.print(f"wrote {folder / 'best.yaml'} (the study: {place})", highlight=False)
    else:
        console.print(f"best {best.value:.6f}: {_inline(best.overrides)}", highlight=False)


def _place(folder: Path, storage: str | None, study: str | None) -> str:
    """The study's database as messages name it (a URL's password masked)."""
    from cogarch.tuning.storage import StudyPlace

    if storage is None:
        return StudyPlace(folder).shown()
    return StudyPlace(folder, storage, study or folder.name).shown()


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
    return best_of(study)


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
        f"{_place(folder, storage, study_name)}; rerun the same command to continue the study",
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
        f"({best.pruned} pruned besides, not counted)",
    )
    for key, value in best.overrides.items():
        table.add_row(key, _fmt(value))
    table.add_row("mean tail pain", f"{best.value:.6f}")
    return table
