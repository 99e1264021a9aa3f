"""What each ``cogarch tune`` study's trials cost: completed and pruned trials, the pruned
share of trials, the run time of all of them (the trials' own start and end times in the
study, so wall time at whatever load the study ran) and the pruned trials' share of it, as a
markdown table (docs/contest.md's run-time tables).

    python tools/experiments/study_costs.py WORK/tune/falcon-paper-6 WORK/tune/dyna-paper-18

A study kept as an archive is rebuilt first (``tools/experiments/study_archive.py load``).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import optuna

HEADER = ("study", "completed", "pruned", "pruned share of trials", "run time (min)",
          "pruned share of run time")


@dataclass(frozen=True)
class Costs:
    """A study's completed and pruned trials and the seconds each kind ran."""

    completed: int
    pruned: int
    completed_seconds: float
    pruned_seconds: float

    def row(self, name: str) -> list[str]:
        total = self.completed_seconds + self.pruned_seconds
        trials = self.completed + self.pruned
        return [name, str(self.completed), f"{self.pruned:,}",
                _share(self.pruned / trials if trials else None), f"{total / 60:.1f}",
                _share(self.pruned_seconds / total if total else None)]


def _share(x: float | None) -> str:
    return "-" if x is None else f"{x:.0%}".replace("%", " %")


def costs(study: optuna.Study) -> Costs:
    """Count the study's completed and pruned trials and add up their run times (a trial
    without both times, such as a running one, is left out)."""
    count = {"COMPLETE": 0, "PRUNED": 0}
    seconds = {"COMPLETE": 0.0, "PRUNED": 0.0}
    for t in study.get_trials(deepcopy=False):
        name = t.state.name
        if name in count and t.datetime_start and t.datetime_complete:
            count[name] += 1
            seconds[name] += (t.datetime_complete - t.datetime_start).total_seconds()
    return Costs(count["COMPLETE"], count["PRUNED"], seconds["COMPLETE"], seconds["PRUNED"])


def main() -> None:
    import optuna

    from cogarch.paper.claims import table
    from cogarch.tuning.study import TuneError, read_study

    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("studies", nargs="+", type=Path)
    args = ap.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    rows = []
    for folder in args.studies:
        try:
            study = read_study(folder)
        except TuneError as exc:
            print(f"error: {exc}", file=sys.stderr)
            sys.exit(2)
        rows.append(costs(study).row(folder.name))
    print(table(HEADER, rows))


if __name__ == "__main__":
    main()
