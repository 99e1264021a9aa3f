"""Experience curves from parameter files: each file's learner run for multiples of its chain's
steps (graded, evaluation seeds), as the experience table and sentences of ``docs/results.md``.

    python tools/experiments/experience_curves.py knowledge/tuned/dyna-paper-10.yaml \\
        knowledge/tuned/ml_paper-paper-10.yaml knowledge/tuned/ml_extended-paper-10.yaml
    python tools/experiments/experience_curves.py FILES... --multiples 1,4,16 --base-seed 28

Each file is a ``--params`` file written by a study (``knowledge/tuned/AGENT-paper-N.yaml``): its
``tuned:`` block names the learner (``ml@paper``, ``dyna``) and the chain (``paper-N``), its
``agents:`` block the parameters. ``cogarch reproduce`` runs the same curves from its own
studies; this runs them from the files a repository ships, so a size's curves can be rerun
without its studies. The runs are those of ``cogarch reproduce`` (the same run specifications),
kept in ``--work`` and resumed from there. ``--multiples`` defaults to 1, 4, 16 (and 64 at 6 and
10 levels), the reproduction's; 1x is the steps the file was tuned at (``tuned.steps``: the
chain's own for the shipped files).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

from cogarch.files.paths import shown_path
from cogarch.errors import CogarchError
from cogarch.experiments.backends import make_backend
from cogarch.experiments.sweep import run_sweep
from cogarch.experiments.tasks import derive_seeds
from cogarch.paper import budget as bc
from cogarch.run.params import ParamsFileError, checked_blocks
from cogarch.scenario.builtin import chain_scenario
from cogarch.scenario.loader import read_yaml_file


def learner_of(path: Path) -> tuple[str, int, int, dict[str, Any]]:
    """A parameter file's learner (its ``tuned.agent``), chain size, steps (``tuned.steps``, the
    chain's own if absent: experience 1x) and parameters; a :class:`CogarchError` when the file
    is not a study's file for a graded ``paper-N`` chain."""
    doc = read_yaml_file(path, error=ParamsFileError)
    blocks = checked_blocks(doc)
    tuned = doc.data.get("tuned") if isinstance(doc.data, dict) else None
    if not isinstance(tuned, dict) or not isinstance(tuned.get("agent"), str):
        raise CogarchError(f"{path}: no 'tuned.agent' (not a file a study wrote)")
    agent, scenario = tuned["agent"], str(tuned.get("scenario", ""))
    name, _, size = scenario.partition("-")
    if name != "paper" or not size.isdigit():
        raise CogarchError(f"{path}: tuned.scenario {scenario!r} is not a paper-N chain")
    if tuned.get("mode", "graded") != "graded":
        raise CogarchError(f"{path}: tuned in mode {tuned.get('mode')!r}; the curves are graded")
    plain = agent.partition("@")[0]
    if list(blocks) != [plain]:
        raise CogarchError(f"{path}: expected one block, for {plain!r}; found {list(blocks)}")
    steps = tuned.get("steps", chain_scenario(int(size)).steps)
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise CogarchError(f"{path}: tuned.steps {steps!r} is not a positive whole number")
    return agent, int(size), steps, blocks[plain]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--multiples", default=None,
                    help="multiples of the chain's steps (default: 1,4,16, and 64 at 6 and 10)")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--base-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", type=Path, default=Path("runs/experience-curves"))
    ap.add_argument("--figure", type=Path, default=None, help="also draw the curves (PNG)")
    args = ap.parse_args()
    try:
        learners = [learner_of(f) for f in args.files]
        wanted = None if args.multiples is None else tuple(
            int(x) for x in args.multiples.split(",") if x.strip())
    except (CogarchError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    if wanted is not None and (not wanted or min(wanted) < 1):
        print("error: --multiples: expected whole numbers from 1", file=sys.stderr)
        sys.exit(2)
    params = {(a, n): over for a, n, _, over in learners}
    base = {n: steps for _, n, steps, _ in learners}
    if len(params) != len(learners):
        print("error: two files for one learner and size", file=sys.stderr)
        sys.exit(2)
    if len(base) != len({(n, steps) for _, n, steps, _ in learners}):
        print("error: files for one size tuned at different steps", file=sys.stderr)
        sys.exit(2)
    multiples = {n: wanted or bc.multiples_at(n) for _, n in params}
    seeds = derive_seeds(args.base_seed, args.seeds)
    tasks = [t for key, over in params.items()
             for t in bc.experience_plan({key: over}, seeds=seeds, multiples=multiples,
                                         steps=base[key[1]])]
    start = time.time()
    out = run_sweep(tasks, backend=make_backend("local", workers=args.workers),
                    out_dir=args.work, replan=True)
    tails = {key: bc.experience_tails(out.records, *key, over, base=base[key[1]],
                                      multiples=multiples[key[1]])
             for key, over in params.items()}
    from cogarch.paper.report import draw_experience, experience_text

    cpu = sum(r["elapsed_seconds"] for r in out.records) / 60
    files = " ".join(shown_path(f) for f in args.files)
    print(f"<!-- python tools/experiments/experience_curves.py {files}"
          + ("" if args.multiples is None else f" --multiples {args.multiples}")
          + f" --seeds {args.seeds} --base-seed {args.base_seed}: {len(tasks)} runs "
          f"({out.ran} now), {(time.time() - start) / 60:.1f} min wall, {cpu:.1f} min in the "
          f"records, load {os.getloadavg()[0]:.1f} -->\n")
    print(experience_text(tails, base=base)[0])
    if args.figure is not None:
        draw_experience(tails, args.figure)
        print(f"wrote {args.figure}", file=sys.stderr)


if __name__ == "__main__":
    main()
