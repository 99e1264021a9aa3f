"""``sweep`` and ``tune`` on a crafter world name: a small sweep file (runs written, Crafter's
metrics in every record, a rerun skipping what is done, the same records again), and a tiny
study (2 trials) whose best.yaml a crafter run takes. Skipped without the crafter extra."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from cogarch.run.record import TIMING_KEYS
from tests.cli_helpers import cli

pytest.importorskip("crafter")

SCENARIO = "crafter:area=16,length=100"
SWEEP = f"""\
name: crafter-small
scenarios: ["{SCENARIO}"]
agents: [random, ml]
seeds: 2
steps: 200
"""


def _records(folder: Path) -> dict[str, dict]:
    return {
        p.name: {k: v for k, v in json.loads(p.read_text()).items() if k not in TIMING_KEYS}
        for p in sorted((folder / "runs").glob("*.json"))
    }


def test_a_sweep_file_on_a_crafter_name_runs_resumes_and_repeats(tmp_path, capsys):
    spec = tmp_path / "crafter.yaml"
    spec.write_text(SWEEP)
    out = tmp_path / "a"
    code, stdout, err = cli(["sweep", str(spec), "-o", str(out), "-w", "1", "-q"], capsys)
    assert code == 0, err
    records = _records(out)
    assert len(records) == 4  # 2 agents x 2 seeds
    for record in records.values():
        assert record["scenario"] == "crafter-area16-length100" and record["steps"] == 200
        world = record["world"]
        assert world["kind"] == "crafter" and len(world["success_rates"]) == 22
        assert world["episodes"] >= 1 and world["score"] is not None
    rows = (out / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 4
    import csv

    from cogarch.experiments.sweep import CRAFTER_COLUMNS, SUMMARY_COLUMNS

    table = list(csv.DictReader(rows))
    assert tuple(table[0]) == SUMMARY_COLUMNS + CRAFTER_COLUMNS
    by_run = {r["run_id"]: r for r in table}
    for name, record in records.items():  # the record's own figures, column by column
        row = by_run[name.removesuffix(".json")]
        assert float(row["crafter_score"]) == record["world"]["score"]
        assert int(row["crafter_episodes"]) == record["world"]["episodes"]
    code, stdout, err = cli(["sweep", str(spec), "-o", str(out), "-w", "1"], capsys)
    assert code == 0, err
    assert "0 run now, 4 already done" in stdout
    again = tmp_path / "b"  # the same file in another folder: the same runs bit for bit
    code, _, err = cli(["sweep", str(spec), "-o", str(again), "-w", "1", "-q"], capsys)
    assert code == 0, err
    assert _records(again) == records


def test_a_bad_crafter_option_in_a_sweep_file_exits_2_in_one_line(tmp_path, capsys):
    spec = tmp_path / "bad.yaml"
    spec.write_text(SWEEP.replace("area=16", "area=8"))
    code, _, err = cli(["sweep", str(spec), "-o", str(tmp_path / "out"), "-q"], capsys)
    assert code == 2
    assert "crafter option area: expected 16 to 256, got 8" in err
    assert "Traceback" not in err and not (tmp_path / "out" / "runs").exists()


def test_a_tiny_study_on_a_crafter_name_and_a_run_with_its_best(tmp_path, capsys):
    pytest.importorskip("optuna", reason="cogarch tune needs Optuna (the tune extra)")
    study = tmp_path / "study"
    code, _, err = cli(["tune", "dyna", SCENARIO, "--trials", "2", "--steps", "200",
                        "--seeds", "1", "-o", str(study), "-q"], capsys)
    assert code == 0, err
    best = yaml.safe_load((study / "best.yaml").read_text())
    assert best["tuned"]["scenario"] == "crafter-area16-length100"
    assert best["tuned"]["trials"] == 2 and best["tuned"]["seeds"] == [1001]
    assert set(best["agents"]) == {"dyna"}
    record = tmp_path / "r.json"
    code, _, err = cli(["run", SCENARIO, "--agent", "dyna", "--params", str(study / "best.yaml"),
                        "--steps", "150", "--seed", "3", "-q", "--out", str(record)], capsys)
    assert code == 0, err
    params = json.loads(record.read_text())["params"]
    assert all(params[k] == v for k, v in best["agents"]["dyna"].items())
    # the same command again continues the study: nothing more to do at 2 trials
    code, _, err = cli(["tune", "dyna", SCENARIO, "--trials", "2", "--steps", "200",
                        "--seeds", "1", "-o", str(study), "-q"], capsys)
    assert code == 0, err
    assert yaml.safe_load((study / "best.yaml").read_text()) == best
