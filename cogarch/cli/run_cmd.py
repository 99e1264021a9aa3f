"""``cogarch run``: one agent on one scenario, a summary table, and the result file."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from cogarch.cli import tables
from cogarch.cli.common import (
    console,
    err_console,
    print_note,
    warn_scenario,
)
from cogarch.cli.options import (
    SCENARIO_HELP,
    ModeName,
    SetValues,
    agent_help,
    quiet_option,
    steps_option,
)
from cogarch.cli.params_option import ParamsFiles
from cogarch.run.checkpoint import CHECKPOINT_EVERY
from cogarch.files.atomic import write_json_atomic
from cogarch.cli.app import command_app
from cogarch.text import escape_controls

if TYPE_CHECKING:
    from cogarch.cli.runplan import RunPlan
    from cogarch.run.callbacks import Callback
    from cogarch.run.checkpointing import Checkpoints
    from cogarch.run.loop import RunResult
    from cogarch.run.pain import CurveSink
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.model import Scenario

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()

#: Runs shorter than this finish too fast for a progress bar to help.
PROGRESS_MIN_STEPS = 20_000


def build_run_summary(record: dict) -> Table:
    """The rich table printed after a run."""
    from cogarch.experiments.aggregate import NO_GRAPH
    from cogarch.run.record import OUTCOME_KEYS

    table = tables.table(
        "metric", "value", title=f"{record['agent']} on {record['scenario']} ({record['mode']})"
    )

    def fmt(key: str, v: object) -> str:
        if v is None:
            return NO_GRAPH if key == "learned_all_at" and not record["graph"] else "never"
        if key == "steps_per_second":
            return f"{v:,.0f}"
        return f"{v:,}" if isinstance(v, int) else f"{v:.4g}" if isinstance(v, float) else str(v)

    for key in (*OUTCOME_KEYS, "steps_per_second"):
        table.add_row(key, fmt(key, record[key]))
    if "stopped_by" in record:  # a callback ended the run early (--stop-when-learned)
        table.add_row("steps_run", fmt("steps_run", record["steps_run"]))
        table.add_row("stopped_by", str(record["stopped_by"]))
    if record.get("graph"):
        table.add_row(
            "graph", f"{record['graph']['nodes']} nodes, {record['graph']['edges']} edges"
        )
    return table


#: ``run``'s options, as parameter types.
ScenarioName = Annotated[str | None, typer.Argument(help=f"{SCENARIO_HELP[:-1]}; default paper-6.")]
Agent = Annotated[str, typer.Option("--agent", "-a", help=agent_help())]
Steps = Annotated[int | None, steps_option(help="Steps to run (default: the file's).")]
Seed = Annotated[int | None, typer.Option("--seed", help="Seed (default: the file's).")]
Out = Annotated[Path | None, typer.Option("--out", "-o", help="Write the result JSON here.")]
Quiet = Annotated[bool, quiet_option()]
Trace = Annotated[bool, typer.Option(
    "--trace", help="Print the agent's reasoning, step by step.")]
TraceLevel = Annotated[str | None, typer.Option(
    "--trace-level", help="all (every step, the default) or events (only steps that learned "
    "something new, a pain's first win, the first choice of each kind); implies --trace.")]
TraceSteps = Annotated[str | None, typer.Option(
    "--trace-steps", help="Trace only steps A to B-1 (A:B, A: or :B); implies --trace.")]
Live = Annotated[bool, typer.Option("--live", help="A live dashboard instead of the trace.")]
TraceFile = Annotated[Path | None, typer.Option(
    "--trace-file", help="Write every step's events here as JSON lines (.jsonl).")]
SaveGraph = Annotated[Path | None, typer.Option(
    "--save-graph", help="Write the learned concept graph (.json .graphml .gexf .dot .mmd).")]
LoadGraph = Annotated[Path | None, typer.Option(
    "--load-graph", help="Warm-start the agent from a concept graph (.json .graphml .gexf); "
    "names not in this scenario are ignored.")]
Checkpoint = Annotated[Path | None, typer.Option(
    "--checkpoint", help="Save the run's whole state here every --checkpoint-every steps "
    "(signed; removed when the run finishes), so --resume continues a killed run exactly.")]
CheckpointEvery = Annotated[int | None, typer.Option(
    "--checkpoint-every", help=f"Steps between checkpoints (default {CHECKPOINT_EVERY:,}).")]
Resume = Annotated[Path | None, typer.Option(
    "--resume", help="Continue the run saved in this checkpoint (give the command that wrote "
    "it); checkpoints keep going to it unless --checkpoint names another file.")]
StopWhenLearned = Annotated[bool, typer.Option(
    "--stop-when-learned", help="End the run at learned_all_at, once the agent's concept graph "
    "holds every rule (the record says steps_run and stopped_by: learned-all); for agents with "
    "a graph.")]
Curve = Annotated[Path | None, typer.Option(
    "--curve", help="Write every step's pain and its 200-step moving average here (CSV: "
    "step,pain,moving_average); the result file keeps a curve of at most 2,001 points.")]


@app.command()
def run(
    scenario: ScenarioName = None,
    agent: Agent = "ml",
    mode: ModeName = None,
    steps: Steps = None,
    seed: Seed = None,
    out: Out = None,
    quiet: Quiet = False,
    trace: Trace = False,
    trace_level: TraceLevel = None,
    trace_steps: TraceSteps = None,
    live: Live = False,
    trace_file: TraceFile = None,
    save_graph: SaveGraph = None,
    set_values: SetValues = None,
    params: ParamsFiles = None,
    load_graph: LoadGraph = None,
    checkpoint: Checkpoint = None,
    checkpoint_every: CheckpointEvery = None,
    resume: Resume = None,
    stop_when_learned: StopWhenLearned = False,
    curve: Curve = None,
) -> None:
    """Run one agent on one scenario and print a summary; --out writes the result file."""
    from cogarch.cli.runplan import RunRequest

    plan = RunRequest(
        agent=agent, mode=mode, steps=steps, seed=seed, sets=tuple(set_values or ()),
        params_files=tuple(params or ()), out=out, quiet=quiet, trace=trace,
        trace_level=trace_level, trace_steps=trace_steps, live=live, trace_file=trace_file,
        save_graph=save_graph, load_graph=load_graph, checkpoint=checkpoint,
        checkpoint_every=checkpoint_every, resume=resume, stop_when_learned=stop_when_learned,
        curve=curve,
    ).check()
    run_plan(plan, scenario)


def run_plan(plan: RunPlan, scenario: str | None) -> None:
    """Read the scenario, run the checked plan on it, write its files, print its summary."""
    from cogarch.cli.common import agent_models
    from cogarch.scenario.builtin import resolve_loaded

    r = plan.request
    loaded = resolve_loaded(scenario, agent_models=agent_models)
    warn_scenario(loaded, escape_controls(scenario or "paper-6"))
    spec = plan.spec(loaded.scenario)
    if r.stop_when_learned:
        plan.check_learner(spec)
    checkpoints = plan.checkpoints(spec)
    if checkpoints is not None and checkpoints.resume is not None:
        err_console.print(
            f"note: continuing from step {checkpoints.resume.step:,} of {spec.steps:,} "
            f"(checkpoint {escape_controls(str(r.resume))})", highlight=False, markup=False,
            soft_wrap=True,
        )
    result = _run_traced(plan, loaded.scenario, spec, checkpoints)
    plan.graphs.save_result(result.graph)
    if r.out is not None:
        write_json_atomic(r.out, result.record)
    if r.checkpoint_path is not None:
        from cogarch.run.checkpoint import remove_checkpoint

        remove_checkpoint(r.checkpoint_path)  # the run finished: nothing left to continue
    if not r.quiet:
        console.print(build_run_summary(result.record))
    from cogarch.agents.custom import GuardedAgent

    if isinstance(result.agent, GuardedAgent) and (note := result.agent.invisible_note()):
        print_note(note)


def _run_traced(
    plan: RunPlan, sc: Scenario, spec: RunSpec, checkpoints: Checkpoints | None
) -> RunResult:
    """The run with its trace outputs open (the trace file ends with the run's record)."""
    from cogarch.run.loop import run_spec

    r, traced = plan.request, plan.traced
    header = {"scenario": sc.name, "agent": spec.label, "mode": spec.mode, "seed": spec.seed,
              "steps": spec.steps}
    resume_mark = plan.trace_mark(checkpoints)
    with _say_how_to_resume(checkpoints, r.checkpoint_path, r.resume, spec.steps), traced.open(
        console, header=header, steps=spec.steps, checkpointed=checkpoints is not None,
        resume=resume_mark,
    ) as (emit, dashboard, writer), ExitStack() as bars:
        if checkpoints is not None:
            checkpoints.trace = writer
        sink = None if r.curve is None else bars.enter_context(open_curve(r.curve))
        # The live dashboard and the printed trace replace the progress bar.
        progress = traced.level is None and not traced.live
        callbacks = _callbacks(plan, spec, checkpoints, bars, progress=progress)
        prepare = plan.graphs.prepare(
            lambda text: err_console.print(
                f"note: {text}", highlight=False, markup=False, soft_wrap=True
            ),
            attach=None if dashboard is None else dashboard.attach,
        )
        result = run_spec(spec, scenario=sc, emit=emit, prepare=prepare, callbacks=callbacks,
                          curve=sink)
        if writer is not None:
            writer.write_record(result.record)  # the trace ends with the run's results
    return result


def _callbacks(
    plan: RunPlan, spec: RunSpec, checkpoints: Checkpoints | None, bars: ExitStack, *,
    progress: bool,
) -> list[Callback]:
    """The run's callbacks: checkpoints, ``--stop-when-learned``, and a progress bar on a
    terminal for a long run (``progress``: nothing else draws the steps)."""
    from cogarch.run.callbacks import ProgressCallback, StopWhenLearned

    callbacks: list[Callback] = [] if checkpoints is None else [checkpoints]
    if plan.request.stop_when_learned:
        callbacks.append(StopWhenLearned())
    if (progress and not plan.request.quiet and console.is_terminal
            and spec.steps >= PROGRESS_MIN_STEPS):
        from rich.progress import Progress

        bar = bars.enter_context(Progress(console=console, transient=True))
        task = bar.add_task(f"{spec.label} on {spec.scenario_name}", total=spec.steps)
        callbacks.append(ProgressCallback(lambda done, _total: bar.update(task, completed=done)))
    return callbacks


@contextmanager
def open_curve(path: Path) -> Iterator[CurveSink]:
    """A sink writing the run's pain to ``path`` as CSV; the file appears whole when the run
    finishes, or not at all."""
    from cogarch.files.atomic import atomic_path
    from cogarch.run.pain import csv_sink

    with atomic_path(path, suffix=".csv") as tmp, open(tmp, "w", encoding="utf-8") as fh:
        yield csv_sink(fh)


@contextmanager
def _say_how_to_resume(
    checkpoints: Checkpoints | None, path: Path | None, resumed: Path | None, steps: int
) -> Iterator[None]:
    """When Ctrl-C, SIGTERM or SIGHUP stops a checkpointed run: what was kept, how to go on."""
    try:
        yield
    except BaseException as exc:
        from cogarch.cli.main import stop_signal

        if checkpoints is not None and path is not None and stop_signal(exc) is not None:
            err_console.print(
                _kept(checkpoints, path, resumed, steps),
                highlight=False, markup=False, soft_wrap=True,
            )
        raise


def _kept(checkpoints: Checkpoints, path: Path, resumed: Path | None, steps: int) -> str:
    """``stopped: CK holds steps 0 to N ...; to continue: cogarch run ... --resume CK``."""
    import shlex
    import sys

    from cogarch.run.checkpoint import read_checkpoint
    from cogarch.errors import CogarchError

    for where in dict.fromkeys(p for p in (path, resumed) if p is not None):
        try:
            step = read_checkpoint(where, binding=checkpoints.binding).step
        except CogarchError:
            continue
        args = _without_resume(sys.argv[1:])
        again = shlex.join(["cogarch", *args, "--resume", str(where)])
        return escape_controls(
            f"stopped: the checkpoint {where} keeps the run up to step {step:,} of {steps:,} "
            f"(with the trace file so far); the result and graph files are written when it "
            f"finishes. To continue from step {step:,}: {again}"
        )
    return escape_controls(
        f"stopped before the first checkpoint (every {checkpoints.every:,} steps): nothing was "
        "kept to resume; rerun the command to start again"
    )


def _without_resume(args: list[str]) -> list[str]:
    """The command's arguments without its ``--resume FILE`` (the message adds the right one)."""
    kept: list[str] = []
    skip = False
    for arg in args:
        if skip:
            skip = False
        elif arg == "--resume":
            skip = True
        elif not arg.startswith("--resume="):
            kept.append(arg)
    return kept

