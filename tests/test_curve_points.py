"""tools/experiments/curve_points.py: the tables read the planned runs only, and quote their
records."""

from __future__ import annotations

import json

from cogarch.experiments.backends import SerialBackend
from cogarch.experiments.sweep import run_sweep
from cogarch.experiments.sweepfile import parse_sweep, plan
from tools.experiments.curve_points import planned_records, table

SMALL = "levels: [2]\nmodes: [graded]\nagents: [oracle, random]\nseeds: {n}\nsteps: 400\n"


def test_only_the_planned_runs_are_read_and_the_table_quotes_them(tmp_path):
    run_sweep(plan(parse_sweep(SMALL.format(n=3))), backend=SerialBackend(), out_dir=tmp_path)
    run_sweep(plan(parse_sweep(SMALL.format(n=2))), backend=SerialBackend(), out_dir=tmp_path,
              replan=True)  # a third seed's files stay on disk, unplanned
    records = planned_records(tmp_path)
    assert len(records) == 4 and len(list((tmp_path / "runs").glob("*.json"))) == 6
    text = table(records, ["random", "oracle", "ghost"], [100])
    rows = text.splitlines()[2:]
    assert [r.split(" | ")[0] for r in rows] == ["| random", "| oracle"]  # the order asked
    oracle = [r for r in records if r["agent"] == "oracle"]
    mean = sum(r["tail_pain"] for r in oracle) / 2
    at_100 = sum(dict(map(tuple, r["pain_moving_average"]))[100] for r in oracle) / 2
    assert f"| oracle | 2 | {mean:.4f} |" in rows[1] and f"| {at_100:.3f} |" in rows[1]
    assert json.loads((tmp_path / "manifest.json").read_text())["runs"] == [
        r["run_id"] for r in records]
