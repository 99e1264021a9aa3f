"""Run the contest's studies in an order of your choosing, each exactly as ``cogarch reproduce``
runs it, two at a time, resumable, and kept as archives.

    python tools/experiments/contest_studies.py WORK --studies knowledge/studies \\
        --job falcon 6 64 --job ml@extended 10 64 --job dyna 14 64

Each ``--job AGENT LEVELS TRIALS`` is one study of the contest (``cogarch.paper.tuned``: graded
``paper-LEVELS``, the chain's steps, ``--tune-seeds`` tuning seeds, the contest's sampler seed
for that learner and size), run in ``WORK/tune/`` until its trials have used a budget of TRIALS
(trials' worth of runs: a pruned trial counts the share of its runs it ran); the jobs
start in the order given, ``--workers`` at a time. So ``cogarch reproduce --work WORK`` with the
same budget finds them done (or goes on from where they stopped) and runs only the evaluation.
With ``--studies DIR`` each of the jobs' studies WORK lacks is rebuilt from its archive first,
and the archives of the jobs' studies that ran are written at the end, or when SIGTERM or
Ctrl-C stops the command (its running trials are lost, as after any kill; the next run draws
them again). Other studies in WORK are left alone: another process may be running them.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from types import FrameType

from cogarch.errors import CogarchError


def _stop(signum: int, _frame: FrameType | None) -> None:
    raise KeyboardInterrupt(signum)


def main() -> None:
    from cogarch.agents import AGENTS
    from cogarch.paper.tuned import _one_study, study_folder
    from cogarch.tuning.archive import load_studies, save_studies
    from cogarch.tuning.storage import STUDY_DB
    from cogarch.tuning.study import studies_in_processes

    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("work", type=Path, help="the reproduce work folder (its tune/ is used)")
    ap.add_argument("--job", nargs=3, action="append", required=True,
                    metavar=("AGENT", "LEVELS", "TRIALS"))
    ap.add_argument("--tune-seeds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--studies", type=Path, help="where the studies' archives are kept")
    args = ap.parse_args()
    jobs: list[tuple[str, int, int]] = []
    for agent, levels, trials in args.job:
        if agent.split("@")[0] not in AGENTS or not levels.isdigit() \
                or not trials.isdigit() or int(trials) < 1:
            print(f"error: --job {agent} {levels} {trials}: expected a built-in agent, a "
                  "chain size and a count of trials", file=sys.stderr)
            sys.exit(2)
        jobs.append((agent, int(levels), int(trials)))
    # only the jobs' studies are rebuilt and archived: another process may be running others
    folders = [study_folder(args.work, a, n) for a, n, _ in jobs]
    signal.signal(signal.SIGTERM, _stop)
    began = time.time()
    try:
        if args.studies is not None and args.studies.is_dir():
            for folder in load_studies(args.studies, root=args.work, only=folders):
                print(f"rebuilt {folder} from {args.studies}", flush=True)
        calls = {(a, n): (_one_study, (a, n, None, args.tune_seeds, trials, str(folder)))
                 for (a, n, trials), folder in zip(jobs, folders)}
        for (agent, n), study in studies_in_processes(calls, workers=args.workers):
            print(f"{agent} on paper-{n}: {study.trials} trials ({study.pruned} pruned), best "
                  f"{study.value:.6f} on the tuning seeds, {study.cpu_seconds:.0f} s of trials",
                  flush=True)
    except CogarchError as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt as stop:
        print("stopped: each study goes on from its database (or its archive) next time",
              file=sys.stderr)
        signum = stop.args[0] if stop.args else int(signal.SIGINT)
        sys.exit(128 + signum)
    finally:
        if args.studies is not None and args.work.is_dir():
            ran = [f for f in folders if (f / STUDY_DB).exists()]
            for path in save_studies(ran, root=args.work, to=args.studies, since=began):
                print(f"archived {path}", flush=True)


if __name__ == "__main__":
    main()
