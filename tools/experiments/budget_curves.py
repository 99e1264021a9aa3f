"""Budget curves of ``cogarch tune`` studies: each study's best-so-far at budgets of 8, 16, 32,
64, 128 trials' worth of runs, run on evaluation seeds, as a markdown table with the saturation
sentences.

    python tools/experiments/budget_curves.py runs/tune-dyna-6 runs/tune-q-6 --seeds 5 --workers 2
    python tools/experiments/budget_curves.py runs/tune-dyna-6 --budgets 8,16,all --base-seed 28

``--budgets`` takes budgets in trials' worth of runs (a completed trial counts 1, a pruned one
the share of its runs it ran: ``cogarch.tuning.study.cost``) and ``all`` (the largest whole
budget the study has used up).

Each folder is a study of a graded ``paper-N`` chain (its agent, scenario, mode and steps are
read from the study). ``--base-seed 0`` gives the reproduction's evaluation seeds; any other
gives seeds the reproduction never uses (checked: none is a tuning seed or one of the first 100
evaluation seeds of base seed 0). ``--write-params DIR`` writes each study's best-so-far at its
largest budget as ``DIR/AGENT-paper-N.yaml`` (the ``--params`` format).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from cogarch.files.paths import shown_path
from cogarch.experiments.backends import make_backend
from cogarch.experiments.sweep import run_sweep
from cogarch.experiments.tasks import derive_seeds
from cogarch.paper import budget as bc
from cogarch.paper.claims import table, tuned_label
from cogarch.tuning.study import TuneError, tally
from cogarch.scenario.builtin import chain_scenario


def main() -> None:
    import optuna

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("studies", nargs="+", type=Path)
    ap.add_argument("--budgets", default=",".join(map(str, bc.BUDGETS)))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--base-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", type=Path, default=Path("runs/budget-curves"))
    ap.add_argument("--write-params", type=Path, default=None, metavar="DIR")
    args = ap.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    words = [x.strip() for x in args.budgets.split(",") if x.strip()]
    budgets = [int(x) for x in words if x != "all"]
    seeds = derive_seeds(args.base_seed, args.seeds)
    if args.base_seed != 0:
        from cogarch.tuning.study import tuning_seeds

        used = set(derive_seeds(0, 100)) | set(tuning_seeds(100))
        if used & set(seeds):
            sys.exit(f"error: --base-seed {args.base_seed}: a seed the reproduction uses")
    curves: dict[tuple[str, int], list[bc.Point]] = {}
    chains: dict[tuple[str, int], bc.ChainStudy] = {}
    for folder in args.studies:
        try:
            chain = bc.read_chain_study(folder)
        except TuneError as exc:
            sys.exit(f"error: {exc}")
        key = (chain.agent, chain.levels)
        # "all": the largest whole budget the study has used up (its best so far today)
        spent = max(1, int(tally(chain.study).runs))
        curves[key] = bc.curve(chain.study, budgets + ([spent] if "all" in words else []))
        chains[key] = chain
    tasks = []
    for key, points in curves.items():
        scenario_steps = chain_scenario(key[1]).steps
        tasks += bc.curve_plan({key: points}, seeds=seeds,
                               steps=None if chains[key].steps == scenario_steps
                               else chains[key].steps)
    start = time.time()
    out = run_sweep(tasks, backend=make_backend("local", workers=args.workers),
                    out_dir=args.work, replan=True)
    cpu = sum(r["elapsed_seconds"] for r in out.records) / 60
    studies = " ".join(shown_path(f) for f in args.studies)
    print(f"<!-- python tools/experiments/budget_curves.py {studies} "
          f"--budgets {args.budgets} --seeds {args.seeds} --base-seed {args.base_seed}: "
          f"{len(tasks)} runs "
          f"({out.ran} now), {(time.time() - start) / 60:.1f} min wall, {cpu:.1f} min in the "
          f"records, load {os.getloadavg()[0]:.1f} -->\n")
    print(table(bc.BUDGET_HEADER, bc.budget_rows(curves, out.records, tuned_label)))
    print()
    for s in bc.budget_sentences(curves, out.records, tuned_label):
        print(f"- {s}")
    if args.write_params is not None:
        from cogarch.tuning.study import TuneSetup, best_of, write_best

        args.write_params.mkdir(parents=True, exist_ok=True)
        for (agent, n), points in curves.items():
            if not points:
                continue
            # the best.yaml a study of the curve's largest budget writes
            chain, budget = chains[(agent, n)], points[-1].budget
            setup = TuneSetup(agent, chain_scenario(n), "graded", chain.steps, chain.seeds,
                              seed=int(chain.attrs["sampler_seed"]))
            best = best_of(chain.study, budget)
            assert best is not None and best.number == points[-1].trial
            path = write_best(setup, args.write_params, best,
                              name=f"{agent.replace('@', '_')}-paper-{n}.yaml")
            print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
