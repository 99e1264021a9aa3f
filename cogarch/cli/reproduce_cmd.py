"""``cogarch reproduce``: the paper's Figs. 2-4, the floors and the Fig. 2 surface, into docs/."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from cogarch.cli.common import console, err_console, flags
from cogarch.cli.app import command_app
from cogarch.cli.options import (
    backend_from_flags,
    backend_option,
    base_seed_option,
    connect_timeout_option,
    progress_bar,
    quiet_option,
    scheduler_option,
    seeds_option,
    split_ints,
    split_names,
    steps_option,
    workers_option,
)
from cogarch.errors import UsageError

if TYPE_CHECKING:
    from cogarch.paper.reproduce import Reproduction
    from cogarch.paper.tuned import Study, TuneBudget
    from cogarch.world.rules import RuleTable

#: This module's commands, mounted lazily on the root (see cogarch.cli.app).
app = command_app()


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


def _budget(
    levels: str | None, trials: int, seeds: int, chosen: tuple[int, ...], *,
    deep: tuple[str | None, int, int],
) -> TuneBudget:
    """The contest's budget from the flags (its sizes must be reproduced sizes)."""
    from cogarch.paper.tuned import DEEP_LEVELS, TUNE_LEVELS, TuneBudget
    from cogarch.tuning.study import MAX_TUNING_SEEDS
    from cogarch.cli.tune_cmd import MAX_TRIALS

    def counts(flag: str, trials: int, flag2: str, seeds: int) -> None:
        if not 1 <= trials <= MAX_TRIALS:
            raise UsageError(f"{flag} {trials}: expected 1 to {MAX_TRIALS:,}")
        if not 1 <= seeds <= MAX_TUNING_SEEDS:
            raise UsageError(f"{flag2} {seeds}: expected 1 to {MAX_TUNING_SEEDS}")

    sizes = _reproduced(levels, "--tune-levels", TUNE_LEVELS, chosen)
    counts("--tune-trials", trials, "--tune-seeds", seeds)
    deep_levels, deep_trials, deep_seeds = deep
    deep_sizes = _reproduced(deep_levels, "--deep-tune-levels", DEEP_LEVELS, chosen)
    counts("--deep-tune-trials", deep_trials, "--deep-tune-seeds", deep_seeds)
    return TuneBudget(levels=sizes, trials=trials, seeds=seeds, deep_levels=deep_sizes,
                      deep_trials=deep_trials, deep_seeds=deep_seeds)


def _reproduced(
    value: str | None, flag: str, default: tuple[int, ...], chosen: tuple[int, ...]
) -> tuple[int, ...]:
    """Chain sizes of one stage: ``default`` unless given, and given ones must be reproduced."""
    from cogarch.scenario.model import MAX_LEVELS

    got = _sizes(value, flag, default, top=MAX_LEVELS)
    if value is not None and (outside := [n for n in got if n not in chosen]):
        raise UsageError(
            f"{flag} {value}: {', '.join(map(str, outside))} not among the sizes "
            f"reproduced (--levels {','.join(map(str, chosen))})"
        )
    return got


def _sizes(
    value: str | None, flag: str, default: tuple[int, ...], *, top: int, low: int = 1,
    empty: bool = True,
) -> tuple[int, ...]:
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


@app.command()
@flags(out="--work")  # its sweeps' folders are under --work: it has no --out
def reproduce(
    seeds: int = seeds_option(
        5, help="Seeds per (level, mode, agent); more seeds reuse the runs made."
    ),
    base_seed: int = base_seed_option(),
    levels: str | None = typer.Option(None, "--levels", help="Chain sizes (default 6,10,14,18)."),
    steps: int | None = steps_option(),
    baseline: str | None = typer.Option(
        None, "--baseline", help="The RL agent drawn in Figs. 3-4 (put first of --rl-agents)."
    ),
    rl_agents: str | None = typer.Option(
        None,
        "--rl-agents",
        help="RL agents set against ML, NAME[@PRESET],..."
        " (default falcon,falcon@cogarch-0.1,q,dyna,dqn,ppo; dqn and ppo need the rl extra).",
    ),
    exact_levels: str | None = typer.Option(
        None,
        "--exact-levels",
        help="Chain sizes (1 to 4) whose lowest achievable average pain (the tables' floor) is "
        "computed exactly by value iteration (default 2,3,4; 'none' to skip them).",
    ),
    surface_levels: str | None = typer.Option(
        None,
        "--surface-levels",
        help="Chain sizes of Fig. 2's surface (default 6,10,14,18; 'none' to skip the surface).",
    ),
    surface_intervals: str | None = typer.Option(
        None, "--surface-intervals", help="Steps between stages (default 25,50,100,250,500)."
    ),
    surface_seeds: str | None = typer.Option(
        None, "--surface-seeds", help="Paired seeds of the surface (default 1-20)."
    ),
    distractor_levels: str | None = typer.Option(
        None,
        "--distractor-levels",
        help="Surface levels also run with distractors (default 6,10,14; 'none' to skip them).",
    ),
    calibration_levels: str | None = typer.Option(
        None,
        "--calibration-levels",
        help="Sizes of the calibration grid (cap, threshold, rate), each with its size's "
        "tuned parameters (default 6,10,14,18; 'none' to skip it).",
    ),
    tune_levels: str | None = typer.Option(
        None,
        "--tune-levels",
        help="Sizes at which every learner (both ML presets, TD-FALCON, Q, Dyna-Q, the oracle) "
        "is tuned with one budget, then run on the evaluation seeds (default 6,10,14,18; 'none' "
        "to skip the contest; each must be one of --levels).",
    ),
    tune_trials: int = typer.Option(12, "--tune-trials", metavar="N",
                                    help="Trials of every study (the same for every learner)."),
    tune_seeds: int = typer.Option(3, "--tune-seeds", metavar="K",
                                   help="Tuning seeds per trial (1001, 1002, ...)."),
    deep_tune_levels: str | None = typer.Option(
        None, "--deep-tune-levels",
        help="Sizes at which DQN and PPO get their smaller budget (default 6,10; 'none': "
        "their defaults everywhere)."),
    deep_tune_trials: int = typer.Option(4, "--deep-tune-trials", metavar="N",
                                         help="Trials of a DQN or PPO study."),
    deep_tune_seeds: int = typer.Option(1, "--deep-tune-seeds", metavar="K",
                                        help="Tuning seeds per DQN or PPO trial."),
    budgets: str | None = typer.Option(
        None, "--budgets",
        help="Completed trials at which each study's best-so-far runs on the evaluation seeds "
        "(the budget curves; default 8,16,32,64,128, a budget not reached is left out; 'none' "
        "to skip them)."),
    experience: str | None = typer.Option(
        None, "--experience",
        help="Multiples of a tuned chain's steps for the experience curves of the best tuned "
        "RL agent and both ML presets (default 1,4,16; 'none' to skip them)."),
    experience_long_levels: str | None = typer.Option(
        None, "--experience-long-levels",
        help="Sizes whose experience curves also run 64x the steps (default 6,10; 'none')."),
    tuned_params: Path = typer.Option(
        Path("knowledge/tuned"), "--tuned-params", metavar="DIR",
        help="Where each study's best parameters go, as AGENT-paper-N.yaml (the --params "
        "format)."),
    work: Path = typer.Option(Path("runs/reproduce"), "--work", help="Sweep folder (resumable)."),
    docs: Path = typer.Option(Path("docs"), "--docs", help="Where results.md and figures/ go."),
    workers: int = workers_option(2, help="Parallel runs."),
    backend: str = backend_option(),
    scheduler: str | None = scheduler_option(),
    connect_timeout: float = connect_timeout_option(),
    storage: str | None = typer.Option(
        None, "--storage", metavar="URL", help="An Optuna RDB storage for the studies (e.g. "
        "postgresql://USER:PASSWORD@HOST/DB), each named reproduce-FOLDER (default: a study.db "
        "in each study's folder under --work).",
    ),
    fresh: bool = typer.Option(
        False, "--fresh", help="Delete earlier run files and studies in --work first."
    ),
    quiet: bool = quiet_option(help="No progress bar."),
) -> None:
    """Run the reproduction, write docs/results.md's tables and docs/figures/*.png."""
    from cogarch.agents import agent_entry
    from cogarch.scenario.model import MAX_LEVELS, check_seed, check_seed_count, check_steps
    from cogarch.paper import report
    from cogarch.paper import reproduce as rp
    from cogarch.experiments.plots import new_figure
    from cogarch.paper import budget as bc
    from cogarch.cli.tune_cmd import MAX_TRIALS

    check_seed_count(seeds)
    if steps is not None:
        check_steps(steps)
    check_seed(base_seed, field="base_seed")
    chosen = tuple(split_ints(levels, "--levels") or rp.LEVELS)
    if any(not 1 <= n <= MAX_LEVELS for n in chosen) or len(set(chosen)) != len(chosen):
        raise UsageError(f"--levels {levels}: expected distinct sizes from 1 to {MAX_LEVELS}")
    from cogarch.agents import AgentSpec
    from cogarch.errors import FieldError
    from cogarch.scenario.builtin import chain_scenario
    from cogarch.world import World

    names = split_names(rl_agents, "--rl-agents") or list(rp.RL_AGENTS)
    if baseline is not None:
        names = [baseline, *(n for n in names if n != baseline)]
    rules = World(chain_scenario(2)).rules  # any world: the agents are only built, not run
    for name in dict.fromkeys((*names, "oracle", "random")):
        try:
            AgentSpec.parse(name)
        except FieldError as exc:
            raise UsageError(f"--rl-agents {name}: {exc}") from None
        agent_entry(name.split("@")[0])
        if name.split("@")[0] == "ml":
            flag = "--baseline" if name == baseline else "--rl-agents"
            raise UsageError(f"{flag} {name}: the RL agents must be other agents than ML")
    setup = rp.Setup(
        seeds=seeds,
        base_seed=base_seed,
        levels=chosen,
        steps=steps,
        rl_agents=tuple(dict.fromkeys(names)),
        exact_levels=_sizes(exact_levels, "--exact-levels", rp.EXACT, top=4),
        surface_levels=_sizes(
            surface_levels, "--surface-levels", rp.SURFACE_LEVELS, top=MAX_LEVELS
        ),
        surface_intervals=_sizes(
            surface_intervals, "--surface-intervals", rp.SURFACE_INTERVALS, top=100_000, empty=False
        ),
        surface_seeds=_sizes(surface_seeds, "--surface-seeds", rp.SURFACE_SEEDS, top=2**62, low=0,
                             empty=False),
        distractor_levels=_sizes(
            distractor_levels, "--distractor-levels", rp.DISTRACTOR_LEVELS, top=MAX_LEVELS
        ),
        calibration_levels=_reproduced(calibration_levels, "--calibration-levels",
                                       rp.CALIBRATION_LEVELS, chosen),
        tune=_budget(tune_levels, tune_trials, tune_seeds, chosen,
                     deep=(deep_tune_levels, deep_tune_trials, deep_tune_seeds)),
        budgets=_sizes(budgets, "--budgets", bc.BUDGETS, top=MAX_TRIALS),
        experience=_sizes(experience, "--experience", bc.MULTIPLES, top=1_000),
        experience_long_levels=_reproduced(experience_long_levels, "--experience-long-levels",
                                           bc.LONG_LEVELS, chosen),
    )
    _check_installed(list(dict.fromkeys(names)), rules)
    new_figure(width=1, height=1)  # matplotlib is needed: fail before the runs, not after
    try:
        import optuna  # noqa: F401  (the floors' search and the contest are studies)
    except ImportError:
        raise UsageError(
            "cogarch reproduce needs Optuna (the floors' search and the contest are tuning "
            "studies): pip install 'cogarch[tune]'"
        ) from None
    if backend == "dask" and scheduler is not None and storage is None:
        raise UsageError(
            "--backend dask --scheduler: the cluster's workers cannot reach the studies' "
            "study.db files under --work; give --storage URL (a database they all reach)"
        )
    if storage is not None:
        from cogarch.tuning.storage import parse_url

        parse_url(storage)  # an unknown dialect or a missing driver: before any run
    be = backend_from_flags(backend, workers, scheduler, connect_timeout)
    if (work.exists() or work.is_symlink()) and not work.is_dir():
        raise UsageError(f"--work {work}: is not a folder (the sweep folder reproduce resumes)")
    try:
        (docs / "figures").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(
            f"--docs {docs}: cannot create {docs / 'figures'} ({exc.strerror or exc})"
        ) from None
    if setup.tuned:
        try:
            tuned_params.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(
                f"--tuned-params {tuned_params}: cannot create it ({exc.strerror or exc})"
            ) from None
    if fresh:
        for folder in (work, *rp.sub_folders(work)):
            if (folder / "manifest.json").exists():
                remove_sweep_files(folder)
        for folder in rp.study_folders(work):
            remove_study_files(folder)
    total = setup.total_runs()

    def on_study(study: Study) -> None:
        if not quiet:
            err_console.print(
                f"tuned {study.agent} on paper-{study.levels}: {study.trials} trials "
                f"({study.pruned} pruned), best tail pain {study.value:.4f} on the tuning seeds",
                highlight=False,
            )

    with progress_bar(total, "reproduce", quiet=quiet) as on_result:
        rep = rp.run_reproduction(setup, work_dir=work, backend=be, on_result=on_result,
                                  on_study=on_study, storage=storage)
    paths = report.write_figures(rep, docs / "figures")
    from cogarch.cli.reproduce_line import command_line

    command = command_line(setup, workers=rep.workers, work=rep.work_dir, docs=docs)
    report.update_results(docs / "results.md",
                          report.generated_section(rep, docs=docs, command=command))
    shipped = write_tuned_params(rep, tuned_params)
    console.print(
        f"{rep.ran + rep.resumed} runs ({rep.ran} now) in {rep.seconds / 60:.1f} min; wrote "
        f"{docs / 'results.md'} and {', '.join(str(p) for p in paths.values())}"
        + (f"; {len(shipped)} parameter files in {tuned_params}" if shipped else ""),
        highlight=False,
    )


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
