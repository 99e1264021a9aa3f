"""``cogarch compare``: several agents x seeds on one scenario; table, text curves, plot."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.table import Table

from cogarch.cli import tables
from cogarch.cli.common import console, print_note, warn_scenario
from cogarch.cli.app import command_app
from cogarch.cli.options import (
    SCENARIO_HELP,
    BackendName,
    ConnectTimeout,
    ModeName,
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
from cogarch.cli.params_option import ParamsFiles
from cogarch.text import escape_controls

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

#: Points of the text curve table.
CHECKPOINTS = 8

#: ``compare``'s own options, as parameter types.
Scenario = Annotated[str, typer.Argument(help=SCENARIO_HELP)]
Agents = Annotated[str, typer.Option("--agents", help="Agents, first is the reference.")]
Seeds = Annotated[int | None, seeds_option(help="Number of seeds (default 5).")]
BaseSeed = Annotated[int, base_seed_option()]
Steps = Annotated[int | None, steps_option(help="Steps per run (default: the file's).")]
Plot = Annotated[Path | None, typer.Option("--plot", help="Write the curves as a PNG here.")]
Out = Annotated[Path | None, typer.Option(
    "--out", "-o", help="Keep run files, summary and manifest in this folder (resumable).")]
Workers = Annotated[int | None, workers_option()]
Scheduler = Annotated[str | None, scheduler_option()]
Quiet = Annotated[bool, quiet_option(help="No progress bar, no tables.")]


def comparison_table(cmp: Any) -> Table:
    """Per agent: learned_all_at, converged_at, tail pain, and the tail ratio to the first agent."""
    from cogarch.experiments.aggregate import CONVERGED_NOTE, ratio_text

    ratios = cmp.tail_ratios()
    table = tables.table(
        "agent",
        "learned_all_at",
        "converged_at",
        "tail pain",
        "mean pain",
        f"tail / {cmp.reference}",
        title=f"{cmp.scenario} ({cmp.mode}): {len(cmp.records[cmp.reference])} seeds",
    )
    for s in cmp.summaries():
        r = ratios.get(s.agent)
        ratio = "-" if r is None else ratio_text(r) if len(r) > 1 else f"{r[0]:.3g}"
        table.add_row(
            s.agent,
            fmt_stat(s.learned_all_at, applies=has_graph(cmp.records[s.agent])),
            s.converged_text,
            f"{s.tail_pain_mean:.4f} ± {s.tail_pain_sd:.4f}",
            f"{s.mean_pain:.4f}",
            ratio,
        )
    table.caption = (  # plain text: the console prints no markup (no escape needed)
        "step counts: median [min-max] over the runs that reached it, then runs/seeds; "
        "tail = mean pain over the last 25 %; ratio = geometric mean [min-max] over "
        f"paired seeds; {CONVERGED_NOTE}"
    )
    return table


def crafter_table(cmp: Any) -> Table | None:
    """Crafter's own metrics per agent (its score, episodes, reward, length, and the success
    rate of every achievement), mean over seeds; None when the runs are not crafter runs."""
    from cogarch.experiments.crafter import is_crafter, summarize_crafter

    if not all(is_crafter(cmp.records[a]) for a in cmp.agents):
        return None
    summaries = [summarize_crafter(a, cmp.records[a]) for a in cmp.agents]
    table = tables.table(
        "metric", *cmp.agents,
        title="Crafter's metrics over finished episodes, mean over seeds",
    )

    def num(value: float | None, digits: int = 2) -> str:
        return "-" if value is None else f"{value:.{digits}f}"

    table.add_row("score %", *(
        num(s.score_mean) + ("" if s.score_sd is None else f" ± {s.score_sd:.2f}")
        for s in summaries))
    table.add_row("episodes", *(f"{s.episodes:,}" for s in summaries))
    table.add_row("episode reward", *(num(s.reward) for s in summaries))
    table.add_row("episode length", *(num(s.length, 0) for s in summaries))
    for name in summaries[0].success_rates:
        table.add_row(f"{name} %", *(num(s.success_rates.get(name), 1) for s in summaries))
    table.caption = (  # no [ ] in it: rich reads nothing here as markup
        "score = exp(mean(ln(1 + success rate %))) - 1 over the 22 achievements, per seed "
        "(Crafter's compute_scores); a rate is the % of finished episodes that unlocked it"
    )
    return table


def curve_table(cmp: Any) -> Table:
    """The moving-average curves (mean over seeds) and ratio curves at a few checkpoints."""
    bands = cmp.bands()
    steps = next(iter(bands.values())).steps
    idx = np.unique(
        np.linspace(0, len(steps) - 1, min(CHECKPOINTS, len(steps))).round().astype(int)
    )
    table = tables.table(
        "step",
        *(f"{int(steps[i]):,}" for i in idx),
        title="moving average of P_p (window 200), mean over seeds",
    )
    for agent, band in bands.items():
        table.add_row(agent, *(f"{band.center[i]:.3f}" for i in idx))
    for agent, band in cmp.ratio_bands().items():
        table.add_row(f"{agent}/{cmp.reference}", *(f"{band.center[i]:.3g}" for i in idx))
    return table


@app.command()
def compare(
    scenario: Scenario,
    agents: Agents = "ml,falcon",
    seeds: Seeds = None,
    seed_list: SeedList = None,
    base_seed: BaseSeed = 0,
    mode: ModeName = None,
    steps: Steps = None,
    plot: Plot = None,
    out: Out = None,
    workers: Workers = None,
    backend: BackendName = "local",
    scheduler: Scheduler = None,
    connect_timeout: ConnectTimeout = 10.0,
    set_values: SetValues = None,
    params: ParamsFiles = None,
    quiet: Quiet = False,
) -> None:
    """Compare agents on one scenario over seeds: curves with spread, ratio curve, a table."""
    from cogarch.cli.common import agent_models
    from cogarch.cli.compare_request import CompareRequest
    from cogarch.experiments.compare import compare as run_compare
    from cogarch.scenario.builtin import resolve_loaded

    checked = CompareRequest(
        agents=agents, seeds=seeds, seed_list=seed_list, mode=mode, steps=steps, plot=plot,
        workers=workers, backend=backend, scheduler=scheduler, connect_timeout=connect_timeout,
        sets=tuple(set_values or ()), params_files=params,
    ).check()
    loaded = resolve_loaded(scenario, agent_models=agent_models)
    sc = loaded.scenario
    warn_scenario(loaded, escape_controls(scenario))
    with progress_bar(checked.runs, f"compare on {sc.name}", quiet=quiet) as on_result:
        cmp = run_compare(
            sc, agents=checked.agents, seeds=checked.seeds, base_seed=base_seed,
            mode=checked.mode, steps=steps, backend=checked.backend, out_dir=out,
            on_result=on_result, on_note=print_note, overrides=checked.overrides,
        )
    if plot is not None:
        from cogarch.experiments.plots import comparison

        comparison(cmp, plot, threshold=sum(p.threshold for p in sc.pains.values()))
    if not quiet:
        console.print(comparison_table(cmp))
        if (crafter := crafter_table(cmp)) is not None:
            console.print(crafter)
        console.print(curve_table(cmp))
        if plot is not None:
            console.print(f"wrote {plot}", highlight=False)
