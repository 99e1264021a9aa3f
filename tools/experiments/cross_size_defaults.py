"""One default set per learner: its studies' best trials, each run at every chain size on the
tuning seeds, ranked by the geometric mean over sizes of their tail pain (issue 28).

    python tools/experiments/cross_size_defaults.py WORK/tune/dyna-paper-6 WORK/tune/dyna-paper-10
    python tools/experiments/cross_size_defaults.py WORK/tune/q-paper-* --levels 6,10,14,18

Every folder is a study of one learner on a graded ``paper-N`` chain (as ``cogarch reproduce``
or ``cogarch tune`` writes them); its tuning seeds are the study's own. The evaluation seeds are
not used. Prints a markdown table, best first, and the winner's overrides as YAML;
``--write-params FILE`` also writes the winner in the ``--params`` format, with where it came
from.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from cogarch.files.paths import shown_path
from cogarch.experiments.backends import make_backend
from cogarch.experiments.sweep import run_sweep
from cogarch.paper import defaults as d
from cogarch.paper.claims import table

if TYPE_CHECKING:
    import optuna


def _load(folder: Path) -> tuple[str, int, list[int], optuna.Study]:
    from cogarch.paper.budget import read_chain_study
    from cogarch.tuning.study import TuneError

    try:
        chain = read_chain_study(folder)
    except TuneError as exc:
        sys.exit(f"error: {exc}")
    return chain.agent, chain.levels, list(chain.seeds), chain.study


def main() -> None:
    import optuna
    import yaml

    from cogarch.tuning.study import TuneError

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("studies", nargs="+", type=Path)
    ap.add_argument("--levels", default="6,10,14,18")
    ap.add_argument("--per-study", type=int, default=d.PER_STUDY)
    ap.add_argument("--budget", type=int, default=None,
                    help="propose only from the trials a study of this budget (trials' worth "
                         "of runs) runs; default: every trial")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", type=Path, default=Path("runs/cross-size-defaults"))
    ap.add_argument("--write-params", type=Path, default=None, metavar="FILE")
    args = ap.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    levels = [int(x) for x in args.levels.split(",") if x.strip()]
    loaded = [_load(f) for f in args.studies]
    agents = {a for a, _, _, _ in loaded}
    seed_sets = {tuple(s) for _, _, s, _ in loaded}
    if len(agents) != 1 or len(seed_sets) != 1:
        sys.exit(f"error: the studies must be of one learner on one set of tuning seeds; got "
                 f"{sorted(agents)} on {sorted(seed_sets)}")
    agent, seeds = agents.pop(), list(seed_sets.pop())
    try:
        cands = d.candidates({n: study for _, n, _, study in loaded}, k=args.per_study,
                             budget=args.budget)
    except TuneError as exc:  # a budget that is not a positive whole number
        sys.exit(f"error: --budget: {exc}")
    tasks = d.default_plan(agent, cands, levels=levels, seeds=seeds)
    start = time.time()
    out = run_sweep(tasks, backend=make_backend("local", workers=args.workers),
                    out_dir=args.work, replan=True)
    cpu = sum(r["elapsed_seconds"] for r in out.records) / 60
    ranked = d.standings(agent, cands, out.records, levels=levels)
    print(f"<!-- python tools/experiments/cross_size_defaults.py "
          f"{' '.join(shown_path(f) for f in args.studies)} --levels {args.levels} --per-study "
          f"{args.per_study}{'' if args.budget is None else f' --budget {args.budget}'}: "
          f"{len(tasks)} runs ({out.ran} now) on tuning seeds {seeds}, "
          f"{(time.time() - start) / 60:.1f} min wall, {cpu:.1f} min in the records, load "
          f"{os.getloadavg()[0]:.1f} -->\n")
    header = ("candidate", "its study's value", *(f"{n} levels" for n in levels),
              "geometric mean")
    print(table(header, [[s.candidate.name, f"{s.candidate.value:.4f}",
                          *(f"{s.tails[n]:.4f}" for n in levels), f"{s.score:.4f}"]
                         for s in ranked]))
    for s in ranked:  # a candidate's runs at its own size repeat its trial's (same specs)
        own = s.tails.get(s.candidate.levels)
        if own is not None and abs(own - s.candidate.value) > 1e-9:
            print(f"\nwarning: {s.candidate.name}: {own:.6f} here, {s.candidate.value:.6f} in "
                  "its study", file=sys.stderr)
    print(f"\nBest across sizes: {ranked[0].candidate.name}\n")
    print(yaml.safe_dump(ranked[0].candidate.overrides, sort_keys=True).rstrip())
    if args.write_params is not None:
        from cogarch.agents import AgentSpec
        from cogarch.run.params import write_params

        best = ranked[0]
        write_params(args.write_params, AgentSpec.parse(agent).name, best.candidate.overrides,
                     tuned={
                         "agent": agent, "mode": "graded", "seeds": seeds,
                         "from": f"{best.candidate.name} (its study's value "
                                 f"{best.candidate.value:.6f})",
                         "objective": "geometric mean over sizes of the mean tail pain over "
                                      "the tuning seeds",
                         "levels": levels,
                         "tails": {f"paper-{n}": round(best.tails[n], 6) for n in levels},
                         "value": round(best.score, 6),
                         "candidates": [c.name for c in cands],
                     })
        print(f"wrote {args.write_params}", file=sys.stderr)


if __name__ == "__main__":
    main()
