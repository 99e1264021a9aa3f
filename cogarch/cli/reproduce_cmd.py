"""``cogarch reproduce``: the paper's Figs. 2-4, the floors and the Fig. 2 surface, into docs/."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from cogarch.cli.common import console, err_console, flags
from cogarch.cli.app import command_app
from cogarch.cli.options import (
    BackendName,
    ConnectTimeout,
    base_seed_option,
    progress_bar,
    quiet_option,
    scheduler_option,
    seeds_option,
    steps_option,
    workers_option,
)
from cogarch.cli.reproduce_request import ReproduceRequest
from cogarch.errors import UsageError

if TYPE_CHECKING:
    from cogarch.cli.reproduce_request import ReproducePlan
    from cogarch.paper.reproduce import Reproduction
    from cogarch.paper.tuned import Study

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()


#: ``reproduce``'s options, as parameter types.
Seeds = Annotated[int, seeds_option(
    help="Seeds per (level, mode, agent); more seeds reuse the runs made.")]
BaseSeed = Annotated[int, base_seed_option()]
Levels = Annotated[str | None, typer.Option("--levels", help="Chain sizes (default 6,10,14,18).")]
Steps = Annotated[int | None, steps_option()]
Baseline = Annotated[str | None, typer.Option(
    "--baseline", help="The RL agent drawn in Figs. 3-4 (put first of --rl-agents).")]
RlAgents = Annotated[str | None, typer.Option(
    "--rl-agents", help="RL agents set against ML, NAME[@PRESET],... (default "
    "falcon,falcon@cogarch-0.1,q,dyna,dqn,ppo; dqn and ppo need the rl extra).")]
ExactLevels = Annotated[str | None, typer.Option(
    "--exact-levels", help="Chain sizes (1 to 4) whose lowest achievable average pain (the "
    "tables' floor) is computed exactly by value iteration (default 2,3,4; 'none' to skip "
    "them).")]
SurfaceLevels = Annotated[str | None, typer.Option(
    "--surface-levels", help="Chain sizes of Fig. 2's surface (default 6,10,14,18; 'none' to "
    "skip the surface).")]
SurfaceIntervals = Annotated[str | None, typer.Option(
    "--surface-intervals", help="Steps between stages (default 25,50,100,250,500).")]
SurfaceSeeds = Annotated[str | None, typer.Option(
    "--surface-seeds", help="Paired seeds of the surface (default 1-20).")]
DistractorLevels = Annotated[str | None, typer.Option(
    "--distractor-levels", help="Surface levels also run with distractors (default 6,10,14; "
    "'none' to skip them).")]
CalibrationLevels = Annotated[str | None, typer.Option(
    "--calibration-levels", help="Sizes of the calibration grid (cap, threshold, rate), each "
    "with its size's tuned parameters (default 6,10,14,18; 'none' to skip it).")]
TuneLevels = Annotated[str | None, typer.Option(
    "--tune-levels", help="Sizes at which every learner (both ML presets, TD-FALCON, Q, "
    "Dyna-Q, the oracle) is tuned with one budget, then run on the evaluation seeds (default "
    "6,10,14,18; 'none' to skip the contest; each must be one of --levels).")]
TuneTrials = Annotated[int, typer.Option(
    "--tune-trials", metavar="N", help="Trials of every study (the same for every learner).")]
TuneSeeds = Annotated[int, typer.Option(
    "--tune-seeds", metavar="K", help="Tuning seeds per trial (1001, 1002, ...).")]
DeepTuneLevels = Annotated[str | None, typer.Option(
    "--deep-tune-levels", help="Sizes at which DQN and PPO get their smaller budget (default "
    "6,10; 'none': their defaults everywhere).")]
DeepTuneTrials = Annotated[int, typer.Option(
    "--deep-tune-trials", metavar="N", help="Trials of a DQN or PPO study.")]
DeepTuneSeeds = Annotated[int, typer.Option(
    "--deep-tune-seeds", metavar="K", help="Tuning seeds per DQN or PPO trial.")]
TabularTuneTrials = Annotated[int, typer.Option(
    "--tabular-tune-trials", metavar="N",
    help="Trials of Q's and Dyna-Q's studies at 6 and 10 levels, where their trials cost "
    "seconds (0: --tune-trials).")]
Budgets = Annotated[str | None, typer.Option(
    "--budgets", help="Completed trials at which each study's best-so-far runs on the "
    "evaluation seeds (the budget curves; default 8,16,32,64,128, a budget not reached is left "
    "out; 'none' to skip them).")]
Experience = Annotated[str | None, typer.Option(
    "--experience", help="Multiples of a tuned chain's steps for the experience curves of the "
    "best tuned RL agent and both ML presets (default 1,4,16; 'none' to skip them).")]
ExperienceLongLevels = Annotated[str | None, typer.Option(
    "--experience-long-levels", help="Sizes whose experience curves also run 64x the steps "
    "(default 6,10; 'none').")]
TunedParams = Annotated[Path, typer.Option(
    "--tuned-params", metavar="DIR", help="Where each study's best parameters go, as "
    "AGENT-paper-N.yaml (the --params format).")]
Work = Annotated[Path, typer.Option("--work", help="Sweep folder (resumable).")]
Docs = Annotated[Path, typer.Option("--docs", help="Where results.md and figures/ go.")]
Workers = Annotated[int, workers_option(help="Parallel runs.")]
Scheduler = Annotated[str | None, scheduler_option()]
Storage = Annotated[str | None, typer.Option(
    "--storage", metavar="URL", help="An Optuna RDB storage for the studies (e.g. "
    "postgresql://USER:PASSWORD@HOST/DB), each named reproduce-FOLDER (default: a study.db in "
    "each study's folder under --work).")]
Studies = Annotated[Path | None, typer.Option(
    "--studies", metavar="DIR", help="Keep every study also as an archive in DIR (e.g. "
    "knowledge/studies): a study --work lacks is rebuilt from its archive first, and the "
    "archives of the studies that ran are written at the end or at a stop.")]
Fresh = Annotated[bool, typer.Option(
    "--fresh", help="Delete earlier run files and studies in --work first.")]
Quiet = Annotated[bool, quiet_option(help="No progress bar.")]
#: The request's defaults, which are the command's.
DEFAULT = ReproduceRequest()


@app.command()
@flags(out="--work")  # its sweeps' folders are under --work: it has no --out
def reproduce(
    seeds: Seeds = DEFAULT.seeds,
    base_seed: BaseSeed = DEFAULT.base_seed,
    levels: Levels = None,
    steps: Steps = None,
    baseline: Baseline = None,
    rl_agents: RlAgents = None,
    exact_levels: ExactLevels = None,
    surface_levels: SurfaceLevels = None,
    surface_intervals: SurfaceIntervals = None,
    surface_seeds: SurfaceSeeds = None,
    distractor_levels: DistractorLevels = None,
    calibration_levels: CalibrationLevels = None,
    tune_levels: TuneLevels = None,
    tune_trials: TuneTrials = DEFAULT.tune_trials,
    tune_seeds: TuneSeeds = DEFAULT.tune_seeds,
    deep_tune_levels: DeepTuneLevels = None,
    deep_tune_trials: DeepTuneTrials = DEFAULT.deep_tune_trials,
    deep_tune_seeds: DeepTuneSeeds = DEFAULT.deep_tune_seeds,
    tabular_tune_trials: TabularTuneTrials = DEFAULT.tabular_tune_trials,
    budgets: Budgets = None,
    experience: Experience = None,
    experience_long_levels: ExperienceLongLevels = None,
    tuned_params: TunedParams = DEFAULT.tuned_params,
    work: Work = DEFAULT.work,
    docs: Docs = DEFAULT.docs,
    workers: Workers = DEFAULT.workers,
    backend: BackendName = DEFAULT.backend,
    scheduler: Scheduler = None,
    connect_timeout: ConnectTimeout = DEFAULT.connect_timeout,
    storage: Storage = None,
    studies: Studies = None,
    fresh: Fresh = False,
    quiet: Quiet = False,
) -> None:
    """Run the reproduction, write docs/results.md's tables and docs/figures/*.png."""
    plan = ReproduceRequest(**locals()).check()  # every parameter is a field, by name
    prepare_folders(plan)
    run_reproduce_plan(plan)


def prepare_folders(plan: ReproducePlan) -> None:
    """Make the docs' figures folder and the tuned parameters' folder (when something is
    tuned); with ``--fresh``, delete the earlier sweeps' files and studies under ``--work``."""
    from cogarch.paper import reproduce as rp

    r = plan.request
    try:
        (r.docs / "figures").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(
            f"--docs {r.docs}: cannot create {r.docs / 'figures'} ({exc.strerror or exc})"
        ) from None
    if plan.setup.tuned:
        try:
            r.tuned_params.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(
                f"--tuned-params {r.tuned_params}: cannot create it ({exc.strerror or exc})"
            ) from None
    if r.fresh:
        for folder in (r.work, *rp.sub_folders(r.work)):
            if (folder / "manifest.json").exists():
                remove_sweep_files(folder)
        for folder in rp.study_folders(r.work):
            remove_study_files(folder)
    if r.studies is not None and r.studies.is_dir():
        from cogarch.tuning.archive import load_studies

        for folder in load_studies(r.studies, root=r.work):
            if not r.quiet:
                err_console.print(f"rebuilt the study {folder} from {r.studies}",
                                  highlight=False)


def run_reproduce_plan(plan: ReproducePlan) -> None:
    """Run the checked reproduction; write its figures, results.md and parameter files."""
    from cogarch.paper import report
    from cogarch.paper import reproduce as rp

    r = plan.request

    def on_study(study: Study) -> None:
        if not r.quiet:
            err_console.print(
                f"tuned {study.agent} on paper-{study.levels}: {study.trials} trials "
                f"({study.pruned} pruned), best tail pain {study.value:.4f} on the tuning seeds",
                highlight=False,
            )

    began = time.time()
    try:
        with progress_bar(plan.setup.total_runs(), "reproduce", quiet=r.quiet) as on_result:
            rep = rp.run_reproduction(plan.setup, work_dir=r.work, backend=plan.backend,
                                      on_result=on_result, on_study=on_study,
                                      storage=r.storage)
    finally:  # at a stop too: the studies' workers have ended by now
        if r.studies is not None:
            save_archives(r.work, r.studies, since=began, quiet=r.quiet)
    paths = report.write_figures(rep, r.docs / "figures")
    report.update_results(r.docs / "results.md",
                          report.generated_section(rep, command=plan.command))
    shipped = write_tuned_params(rep, r.tuned_params)
    console.print(
        f"{rep.ran + rep.resumed} runs ({rep.ran} now) in {rep.seconds / 60:.1f} min; wrote "
        f"{r.docs / 'results.md'} and {', '.join(str(p) for p in paths.values())}"
        + (f"; {len(shipped)} parameter files in {r.tuned_params}" if shipped else ""),
        highlight=False,
    )


def save_archives(work: Path, studies: Path, *, since: float, quiet: bool) -> None:
    """Archive each study under ``work`` whose database changed since ``since`` in
    ``studies`` (what ``--studies`` keeps)."""
    from cogarch.paper import reproduce as rp
    from cogarch.tuning.archive import save_studies

    written = save_studies(rp.study_folders(work), root=work, to=studies, since=since)
    if written and not quiet:
        err_console.print(f"archived {len(written)} studies in {studies}", highlight=False)


def remove_sweep_files(folder: Path) -> None:
    """Delete what a sweep wrote in ``folder`` (run files, summary, manifest), nothing else.

    Only a folder whose manifest says it is a cogarch sweep is touched.
    """
    from cogarch.experiments.records import MAX_RUN_FILE_BYTES
    from cogarch.experiments.sweep import MANIFEST, RUNS, SUMMARY
    from cogarch.files.strictjson import loads_json
    from cogarch.files.regular import read_regular_bytes

    try:
        raw = read_regular_bytes(folder / MANIFEST, MAX_RUN_FILE_BYTES)
        kind = loads_json(raw, source=MANIFEST, error=ValueError).get("kind")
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


def remove_study_files(folder: Path) -> None:
    """Delete a study's database and lock in ``folder`` (what ``run_study`` writes)."""
    for name in ("study.db", "study.lock", "best.yaml"):
        (folder / name).unlink(missing_ok=True)


def write_tuned_params(rep: Reproduction, folder: Path) -> list[Path]:
    """Copy each contest study's ``best.yaml`` to ``folder/AGENT-paper-N.yaml`` (what the
    repository ships in knowledge/tuned/, and ``--params`` takes); ``folder`` exists (it is
    created before the runs)."""
    from cogarch.files.atomic import write_text_atomic

    if rep.contest is None:
        return []
    out = []
    for (agent, n), study in rep.contest.studies.items():
        path = folder / f"{agent.replace('@', '_')}-paper-{n}.yaml"
        write_text_atomic(path, (study.folder / "best.yaml").read_text(encoding="utf-8"))
        out.append(path)
    return out
