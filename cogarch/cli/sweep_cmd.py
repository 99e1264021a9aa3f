"""``cogarch sweep``: levels x modes x agents x seeds in parallel, resumable, with a summary."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.table import Table

from cogarch.cli import tables
from cogarch.cli.common import console, err_console, print_note
from cogarch.cli.options import (
    BackendName,
    ConnectTimeout,
    SeedList,
    SetValues,
    base_seed_option,
    fmt_stat,
    has_graph,
    progress_bar,
    quiet_option,
    scheduler_option,
    seeds_option,
    steps_option,
    workers_option,
)
from cogarch.cli.app import command_app
from cogarch.cli.params_option import ParamsFiles
from cogarch.errors import StopRequest
from cogarch.text import escape_controls

if TYPE_CHECKING:
    from cogarch.cli.sweep_request import SweepPlan

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

#: ``sweep``'s own options, as parameter types.
SpecFile = Annotated[Path | None, typer.Argument(
    help="Sweep YAML (levels, scenarios, modes, agents, seeds, steps); flags override it.",
    metavar="[SWEEP.yaml]")]
Levels = Annotated[str | None, typer.Option(
    "--levels", help="Built-in chain sizes (default, without --scenarios: 6,10,14,18).")]
Scenarios = Annotated[str | None, typer.Option(
    "--scenarios", help="Scenario files or built-in names, comma-separated.")]
Modes = Annotated[str | None, typer.Option(
    "--modes", help="normal,graded (default: each scenario's own).")]
Agents = Annotated[str | None, typer.Option(
    "--agents", help="Agents, e.g. ml,falcon,oracle (default: the file's, or ml,falcon).")]
Seeds = Annotated[int | None, seeds_option(
    help="Number of seeds, derived from --base-seed (default 5).")]
BaseSeed = Annotated[int | None, base_seed_option(help="Root of the derived seeds (default 0).")]
Steps = Annotated[int | None, steps_option()]
Name = Annotated[str | None, typer.Option(
    "--name", help="Sweep name (default: the file's, or 'sweep').")]
Out = Annotated[Path | None, typer.Option(
    "--out", "-o", help="Output folder (default: runs/NAME).")]
Workers = Annotated[int | None, workers_option()]
Scheduler = Annotated[str | None, scheduler_option(
    help="Dask scheduler address (default: a local Dask cluster).")]
Quiet = Annotated[bool, quiet_option()]


def summary_table(records: list[dict[str, Any]], title: str) -> Table:
    """One row per (scenario, mode, agent): runs, learned_all_at, converged_at, tail pain."""
    from cogarch.experiments import aggregate
    from cogarch.experiments.aggregate import CONVERGED_NOTE

    table = tables.table(
        "scenario",
        "mode",
        "agent",
        "runs",
        "learned_all_at",
        "converged_at",
        "tail pain",
        "mean pain",
        title=title,
    )
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault((r["scenario"], r["mode"], r["agent"]), []).append(r)
    for (scenario, mode, agent), rs in groups.items():
        s = aggregate.summarize(agent, rs)
        table.add_row(
            scenario,
            mode,
            agent,
            str(s.runs),
            fmt_stat(s.learned_all_at, applies=has_graph(rs)),
            s.converged_text,
            f"{s.tail_pain_mean:.4f} ± {s.tail_pain_sd:.4f}",
            f"{s.mean_pain:.4f}",
        )
    table.caption = CONVERGED_NOTE
    return table


@contextmanager
def say_what_a_stop_kept(tasks: Sequence[Any], out_dir: Path) -> Iterator[None]:
    """When Ctrl-C, SIGTERM or SIGHUP stops a sweep: one line on stderr saying how many runs
    are kept in the folder and that the same command resumes (issue 32)."""
    try:
        yield
    except (KeyboardInterrupt, StopRequest):
        from cogarch.experiments.sweep import run_path

        kept = sum(1 for t in tasks if run_path(out_dir, t).is_file())
        err_console.print(
            f"stopped: {kept:,} of {len(tasks):,} runs are finished and kept in "
            f"{escape_controls(str(out_dir))}; run the same command again to resume",
            highlight=False, markup=False, soft_wrap=True,
        )
        raise


@app.command()
def sweep(
    spec_file: SpecFile = None,
    levels: Levels = None,
    scenarios: Scenarios = None,
    modes: Modes = None,
    agents: Agents = None,
    seeds: Seeds = None,
    seed_list: SeedList = None,
    base_seed: BaseSeed = None,
    steps: Steps = None,
    name: Name = None,
    out: Out = None,
    workers: Workers = None,
    backend: BackendName = "local",
    scheduler: Scheduler = None,
    connect_timeout: ConnectTimeout = 10.0,
    set_values: SetValues = None,
    params: ParamsFiles = None,
    quiet: Quiet = False,
) -> None:
    """Run a sweep in parallel; rerunning the same sweep skips the runs already finished."""
    from cogarch.cli.sweep_request import SweepRequest

    run_sweep_plan(SweepRequest(
        spec_file=spec_file, levels=levels, scenarios=scenarios, modes=modes, agents=agents,
        seeds=seeds, seed_list=seed_list, base_seed=base_seed, steps=steps, name=name, out=out,
        workers=workers, backend=backend, scheduler=scheduler, connect_timeout=connect_timeout,
        sets=tuple(set_values or ()), params_files=params,
    ).check(), quiet=quiet)


def run_sweep_plan(checked: SweepPlan, *, quiet: bool) -> None:
    """Run a checked sweep with a progress bar, then print its summary table."""
    from cogarch.experiments.sweep import run_sweep

    tasks, title, out_dir = checked.tasks, checked.title, checked.out_dir
    with say_what_a_stop_kept(tasks, out_dir), progress_bar(
        len(tasks), title, quiet=quiet
    ) as on_result:
        outcome = run_sweep(tasks, backend=checked.backend, out_dir=out_dir,
                            specs=checked.manifest_specs, on_result=on_result,
                            on_note=print_note)
    if not quiet:
        console.print(
            summary_table(
                outcome.records,
                f"{title}: {len(tasks)} runs "
                f"({outcome.ran} run now, {outcome.skipped} already done)",
            )
        )
        console.print(
            f"wrote {out_dir}/summary.csv, {out_dir}/manifest.json and "
            f"{len(tasks)} files under {out_dir}/runs",
            highlight=False,
        )
