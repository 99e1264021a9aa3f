"""tools/bench/crafter_speed.py on a tiny setting: both figures (Crafter's own step and the
adapter's) and their ratio come out of one run, and two trees measure alternately; no speed is
asserted. Skipped without the crafter extra."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("crafter")

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "bench" / "crafter_speed.py"


def _bench(*args: str) -> dict:
    done = subprocess.run([sys.executable, str(TOOL), "--steps", "150", "--options",
                           "area=16,length=100", *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_one_run_reports_crafters_step_and_the_adapters_beside_it():
    out = _bench()
    run = out["run"]
    assert run["scenario"] == "crafter-area16-length100" and run["steps"] == 150
    assert run["crafter_step_us"] > 0 and run["adapter_us"] > 0 and run["agent_loop_us"] >= 0
    assert run["adapter_overhead"] == pytest.approx(
        run["adapter_us"] / run["crafter_step_us"], rel=0.05)
    assert len(run["load"]) == 3 and run["episodes_finished"] >= 1
    assert out["crafter_with_image"]["render"] and not out["crafter_without_image"]["render"]
    assert out["crafter_with_image"]["step_us"] > 0


def test_two_trees_are_measured_alternately():
    out = _bench("--compare-tree", str(ROOT), "--repeat", "1")  # round 2 puts "this" first
    assert [list(r) for r in out["rounds"]] == [["other", "this"]]
    assert set(out["median"]) == {"this", "other"}
    assert out["median"]["this"]["adapter_overhead"] > 0
