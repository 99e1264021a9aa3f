"""``cogarch reproduce``: the paper's Figs. 2-4 from one resumable sweep, into docs/."""

from __future__ import annotations

from pathlib import Path

import typer

from cogarch.cli.common import console, err_console
from cogarch.cli.main import app
from cogarch.cli.options import backend_from_flags, progress_bar, split_ints
from cogarch.errors import UsageError


def remove_sweep_files(folder: Path) -> None:
    """Delete what a sweep wrote in ``folder`` (run files, summary, manifest), nothing else.

    Only a folder whose manifest says it is a cogarch sweep is touched.
    """
    import json

    from cogarch.experiments.sweep import MANIFEST, RUNS, SUMMARY

    try:
        kind = json.loads((folder / MANIFEST).read_text(encoding="utf-8")).get("kind")
    except (OSError, ValueError, AttributeError):
        kind = None
    if kind != "cogarch-sweep":
        raise UsageError(
            f"--fresh: {folder} holds no cogarch sweep (no manifest.json); nothing deleted"
        )
    for path in (folder / RUNS).glob("*.json"):
        path.unlink()
    for name in (SUMMARY, MANIFEST):
        (folder / name).unlink(missing_ok=True)


@app.command()
def reproduce(
    seeds: int = typer.Option(10, "--seeds", help="Seeds per (level, mode, agent)."),
    base_seed: int = typer.Option(0, "--base-seed", help="Root of the derived seeds."),
    levels: str | None = typer.Option(None, "--levels", help="Chain sizes (default 6,10,14,18)."),
    steps: int | None = typer.Option(
        None, "--steps", help="Steps per run (default: each scenario's)."
    ),
    baseline: str = typer.Option("falcon", "--baseline", help="The RL agent set against ML."),
    work: Path = typer.Option(Path("runs/reproduce"), "--work", help="Sweep folder (resumable)."),
    docs: Path = typer.Option(Path("docs"), "--docs", help="Where results.md and figures/ go."),
    workers: int = typer.Option(2, "--workers", "-w", help="Parallel runs."),
    backend: str = typer.Option("local", "--backend", help="local (process pool) or dask."),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address."),
    connect_timeout: float = typer.Option(
        10.0, "--connect-timeout", help="Seconds to wait for the Dask scheduler."
    ),
    fresh: bool = typer.Option(False, "--fresh", help="Delete earlier run files in --work first."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
) -> None:
    """Run the reproduction, write docs/results.md's tables and docs/figures/*.png."""
    from cogarch.agents import agent_entry
    from cogarch.scenario.model import check_seed, check_steps
    from cogarch.experiments import report
    from cogarch.experiments import reproduce as rp
    from cogarch.experiments.plots import new_figure
    from cogarch.experiments.sweep import SweepError

    if not 1 <= seeds <= 1000:
        raise UsageError(f"--seeds {seeds}: expected 1 to 1,000")
    if steps is not None:
        check_steps(steps)
    check_seed(base_seed, field="base_seed")
    chosen = tuple(split_ints(levels, "--levels") or rp.LEVELS)
    if any(not 1 <= n <= 200 for n in chosen) or len(set(chosen)) != len(chosen):
        raise UsageError(f"--levels {levels}: expected distinct sizes from 1 to 200")
    for name in dict.fromkeys(("ml", baseline, "oracle", "random")):
        agent_entry(name)
    if baseline == "ml":
        raise UsageError("--baseline ml: the baseline must be another agent than ML")
    setup = rp.Setup(
        seeds=seeds, base_seed=base_seed, levels=chosen, steps=steps, baseline=baseline
    )
    new_figure(width=1, height=1)  # matplotlib is needed: fail before the runs, not after
    be = backend_from_flags(backend, workers, scheduler, connect_timeout)
    try:
        (docs / "figures").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(
            f"--docs {docs}: cannot create {docs / 'figures'} ({exc.strerror or exc})"
        ) from None
    if fresh and (work / "manifest.json").exists():
        remove_sweep_files(work)
    total = len(rp.plan_reproduction(setup.specs()))
    with progress_bar(total, "reproduce", quiet=quiet) as on_result:
        try:
            rep = rp.run_reproduction(setup, work_dir=work, backend=be, on_result=on_result)
        except SweepError as exc:
            err_console.print(f"error: {exc}", markup=False, highlight=False, soft_wrap=True)
            raise typer.Exit(1) from None
    paths = report.write_figures(rep, docs / "figures")
    report.update_results(docs / "results.md", report.generated_section(rep, docs=docs))
    console.print(
        f"{len(rep.records)} runs ({rep.outcome.ran} now) in {rep.seconds / 60:.1f} min; wrote "
        f"{docs / 'results.md'} and {', '.join(str(p) for p in paths.values())}",
        highlight=False,
    )
