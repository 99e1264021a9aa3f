"""Sweeps: the spec and its file, seeds, the plan, result files, summary, manifest, bad input."""

from __future__ import annotations

import csv
import json

import pytest

from cogarch.errors import FieldError, UsageError
from cogarch.experiments.backends import LocalBackend, SerialBackend, make_backend
from cogarch.experiments.sweep import SUMMARY_COLUMNS, run_sweep, summary_csv
from cogarch.experiments.sweepfile import SweepFileError, override, parse_sweep, plan
from cogarch.experiments.tasks import derive_seeds
from cogarch.experiments.tasks import execute
from cogarch.run.spec import RunSpec, scenario_hash
from cogarch.run.record import TIMING_KEYS
from cogarch.scenario.builtin import chain_scenario
from tests.cli_helpers import cli

SMALL = "levels: [2, 3]\nmodes: [graded, normal]\nagents: [oracle, random]\nseeds: 2\nsteps: 300\n"


def deterministic(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in TIMING_KEYS}


def test_derived_seeds_are_stable_prefixes_and_distinct():
    five, ten = derive_seeds(0, 5), derive_seeds(0, 10)
    assert ten[:5] == five and len(set(ten)) == 10
    assert derive_seeds(1, 5) != five
    assert all(0 <= s < 2**63 for s in ten)


def test_plan_is_the_product_in_a_fixed_order_and_seeds_are_shared():
    spec = parse_sweep(SMALL)
    tasks = plan(spec)
    assert len(tasks) == 2 * 2 * 2 * 2
    assert [(t.scenario_name, t.mode, t.agent, t.seed_index) for t in tasks[:3]] == [
        ("paper-2", "graded", "oracle", 0),
        ("paper-2", "graded", "oracle", 1),
        ("paper-2", "graded", "random", 0),
    ]
    seeds = spec.seed_list()
    assert {t.seed for t in tasks if t.seed_index == 1} == {seeds[1]}
    assert len({t.run_id for t in tasks}) == len(tasks)


def test_run_id_changes_with_anything_the_result_depends_on():
    sc = chain_scenario(3)
    base = RunSpec.build(sc, agent="oracle", mode="graded", seed_index=0, seed=7, steps=100)
    variants = [
        RunSpec.build(sc, agent="random", mode="graded", seed_index=0, seed=7, steps=100),
        RunSpec.build(sc, agent="oracle", mode="normal", seed_index=0, seed=7, steps=100),
        RunSpec.build(sc, agent="oracle", mode="graded", seed_index=0, seed=8, steps=100),
        RunSpec.build(sc, agent="oracle", mode="graded", seed_index=0, seed=7, steps=101),
        RunSpec.build(
            chain_scenario(3, rate=0.03),
            agent="oracle",
            mode="graded",
            seed_index=0,
            seed=7,
            steps=100,
        ),
    ]
    assert len({base.run_id, *(v.run_id for v in variants)}) == 6
    assert scenario_hash(sc) == scenario_hash(chain_scenario(3))


def test_execute_matches_a_plain_run():
    from cogarch.run.loop import run

    sc = chain_scenario(3)
    task = RunSpec.build(sc, agent="random", mode="normal", seed_index=0, seed=11, steps=400)
    direct = run(sc, "random", mode="normal", steps=400, seed=11).record
    rec = execute(task)
    assert rec["run_id"] == task.run_id and rec["seed_index"] == 0
    assert deterministic(
        {k: v for k, v in rec.items() if k not in ("run_id", "scenario_hash", "seed_index")}
    ) == deterministic(direct)


def test_sweep_writes_one_file_per_run_a_summary_and_a_manifest(tmp_path):
    spec = parse_sweep(SMALL)
    tasks = plan(spec)
    seen = []
    out = run_sweep(
        tasks,
        backend=SerialBackend(),
        out_dir=tmp_path / "s",
        specs=[spec.model_dump(mode="json")],
        on_result=lambda t, r, skipped: seen.append((t.run_id, skipped)),
    )
    assert out.ran == len(tasks) and out.skipped == 0 and len(seen) == len(tasks)
    files = sorted((tmp_path / "s" / "runs").glob("*.json"))
    assert [f.stem for f in files] == sorted(t.run_id for t in tasks)
    rows = list(csv.DictReader((tmp_path / "s" / "summary.csv").open()))
    assert tuple(rows[0]) == SUMMARY_COLUMNS
    assert [r["run_id"] for r in rows] == [t.run_id for t in tasks]
    assert all(r["learned_all_at"] == "" for r in rows)  # oracle and random have no graph
    manifest = json.loads((tmp_path / "s" / "manifest.json").read_text())
    assert manifest["status"] == "complete" and manifest["runs"] == [t.run_id for t in tasks]
    assert manifest["scenarios"]["paper-3"]["hash"] == scenario_hash(chain_scenario(3))
    assert manifest["specs"][0]["agents"] == ["oracle", "random"]
    assert {"cogarch", "python", "numpy"} <= set(manifest["versions"])
    assert set(manifest["scenarios"]["paper-3"]["agent_params"]) == {"oracle", "random"}


def test_rerun_skips_everything_and_a_different_sweep_is_refused(tmp_path):
    tasks = plan(parse_sweep(SMALL))
    run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path)
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*.json")}
    again = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path)
    assert again.ran == 0 and again.skipped == len(tasks)
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    with pytest.raises(UsageError, match="different sweep"):
        run_sweep(
            plan(parse_sweep(SMALL.replace("seeds: 2", "seeds: 3"))),
            backend=SerialBackend(),
            out_dir=tmp_path,
        )


def test_replan_reuses_the_runs_an_earlier_plan_made_and_describes_the_new_one(tmp_path):
    small = plan(parse_sweep(SMALL))
    run_sweep(small, backend=SerialBackend(), out_dir=tmp_path)
    stamps = {p: p.stat().st_mtime_ns for p in (tmp_path / "runs").glob("*.json")}
    grown = plan(parse_sweep(SMALL.replace("seeds: 2", "seeds: 3")))
    out = run_sweep(grown, backend=SerialBackend(), out_dir=tmp_path, replan=True)
    assert out.skipped == len(small) and out.ran == len(grown) - len(small)
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps  # reused, not rewritten
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["runs"] == [t.run_id for t in grown]
    # Shrinking keeps the extra run files on disk and leaves them out of the summary.
    back = run_sweep(small, backend=SerialBackend(), out_dir=tmp_path, replan=True)
    assert back.ran == 0 and len(list((tmp_path / "runs").glob("*.json"))) == len(grown)
    rows = list(csv.DictReader((tmp_path / "summary.csv").open()))
    assert [r["run_id"] for r in rows] == [t.run_id for t in small]


def test_replan_still_refuses_a_damaged_manifest(tmp_path):
    (tmp_path / "manifest.json").write_text("{not json")
    with pytest.raises(UsageError, match="damaged or foreign"):
        run_sweep(plan(parse_sweep(SMALL)), backend=SerialBackend(), out_dir=tmp_path, replan=True)


def test_a_damaged_run_file_is_redone_and_stray_temporaries_are_removed(tmp_path):
    tasks = plan(parse_sweep(SMALL))
    first = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path)
    victim = tmp_path / "runs" / f"{tasks[3].run_id}.json"
    victim.write_text("{not json")
    stray = tmp_path / "runs" / ".cogarch-abc123"
    stray.write_text("half")
    again = run_sweep(tasks, backend=SerialBackend(), out_dir=tmp_path)
    assert again.ran == 1 and not stray.exists()
    assert summary_csv(again.records) == summary_csv(first.records)


def test_local_pool_gives_the_serial_results(tmp_path):
    tasks = plan(parse_sweep(SMALL))
    serial = run_sweep(tasks, backend=SerialBackend())
    pooled = run_sweep(tasks, backend=LocalBackend(2))
    assert [deterministic(r) for r in pooled.records] == [deterministic(r) for r in serial.records]


def test_sweep_file_errors_are_located():
    with pytest.raises(SweepFileError) as exc:
        parse_sweep(
            "levels: [6]\nagents: [oracle, nobody]\nseeds: []\ncolour: red\n", source="s.yaml"
        )
    text = str(exc.value)
    assert "s.yaml:2:9: agents: unknown agent 'nobody'" in text
    assert "s.yaml:3:8: seeds: empty seed list" in text
    assert "s.yaml:4:1: colour: unknown key 'colour'" in text
    with pytest.raises(SweepFileError, match="aliases"):
        parse_sweep("levels: &l [6]\nscenarios: *l\nagents: [oracle]\n")
    with pytest.raises(SweepFileError, match="nothing to run"):
        parse_sweep("levels: []\nagents: [oracle]\n")


def test_a_sweep_without_agents_or_levels_runs_ml_and_falcon_on_the_paper_sizes():
    spec = parse_sweep("seeds: 2\n")
    assert spec.agents == ["ml", "falcon"] and spec.levels == [6, 10, 14, 18]
    assert parse_sweep("scenarios: [paper-6]\n").levels == []
    assert override(None, levels=[6]).agents == ["ml", "falcon"]


def test_flags_override_the_file_and_bad_values_name_the_field():
    spec = override(parse_sweep(SMALL), seeds=[5, 6, 7], agents=["random"])
    assert spec.seed_list() == [5, 6, 7] and spec.levels == [2, 3] and spec.agents == ["random"]
    with pytest.raises(FieldError, match="^agents: unknown agent 'zzz'") as err:
        override(None, levels=[6], agents=["zzz"])
    assert err.value.field == "agents"
    with pytest.raises(FieldError, match="^seeds: empty seed list"):
        override(None, levels=[6], agents=["oracle"], seeds=[])
    with pytest.raises(FieldError, match="^backend 'spark'"):
        make_backend("spark", workers=1)
    with pytest.raises(FieldError, match="^scheduler: only applies"):
        make_backend("local", workers=2, scheduler="tcp://127.0.0.1:8786")


def test_cli_sweep_from_file_then_resume(tmp_path, capsys):
    spec = tmp_path / "small.yaml"
    spec.write_text(SMALL)
    out = tmp_path / "out"
    code, stdout, _ = cli(["sweep", str(spec), "--workers", "1", "--out", str(out)], capsys)
    assert code == 0 and "16 run now, 0 already done" in stdout
    summary = (out / "summary.csv").read_text()
    code, stdout, _ = cli(["sweep", str(spec), "--workers", "1", "--out", str(out)], capsys)
    assert code == 0 and "0 run now, 16 already done" in stdout
    assert (out / "summary.csv").read_text() == summary


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--levels", "3", "--agents", "oracle,nobody"], "--agents: unknown agent 'nobody'"),
        (["--levels", "3", "--agents", "oracle", "--seed-list", ","], "--seed-list: empty list"),
        (["--levels", "3", "--agents", "oracle", "--seeds", "0"], "--seeds 0: expected 1 to"),
        (["--levels", "x", "--agents", "oracle"], "--levels 'x': expected integers"),
        (["--levels", ",", "--agents", "oracle"], "--levels: empty list"),
        (["--levels", "3", "--agents", "oracle", "--modes", "sideways"], "--modes"),
        (["--levels", "3", "--agents", "oracle", "--workers", "0"], "--workers 0"),
        pytest.param(
            ["--levels", "3", "--agents", "oracle", "--backend", "dask",
             "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1"],
            "cannot reach a Dask scheduler",
            marks=pytest.mark.dask,
        ),
    ],
)
def test_cli_bad_sweep_input_exits_2_and_writes_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    code, _, err = cli(["sweep", *argv, "--out", str(out)], capsys)
    assert code == 2, err
    assert message in err and "Traceback" not in err
    assert not out.exists()


def test_cli_bad_sweep_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("levels: [3]\nagents: [oracle]\nseeds: []\n")
    code, _, err = cli(["sweep", str(bad), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and f"{bad}:3:8: seeds: empty seed list" in err
    code, _, err = cli(["sweep", str(tmp_path / "missing.yaml")], capsys)
    assert code == 2 and "cannot read file" in err


def test_a_scenario_entry_naming_nothing_is_located_in_the_sweep_file(tmp_path, capsys):
    (tmp_path / "bad.yaml").write_text("name: x\nlevels: [[\n")
    sweep = tmp_path / "s.yaml"
    sweep.write_text("scenarios:\n  - paper-6\n  - nosuch-world\nagents: [oracle]\nseeds: 1\n")
    code, _, err = cli(["sweep", str(sweep), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and f"{sweep}:3:5: scenarios[1]: nosuch-world: no such file" in err
    sweep.write_text('scenarios: [paper-6, "crafter:length=x"]\nagents: [oracle]\nseeds: 1\n')
    code, _, err = cli(["sweep", str(sweep), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and f"{sweep}:1:22: scenarios[1]: crafter:length=x: crafter option" in err
    # a scenario file's own mistake stays in that file; a flag's entry has no line to name
    sweep.write_text("scenarios: [bad.yaml]\nagents: [oracle]\nseeds: 1\n")
    code, _, err = cli(["sweep", str(sweep), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "bad.yaml:3:1: YAML syntax error" in err and f"{sweep}:" not in err
    code, _, err = cli(["sweep", str(sweep), "--scenarios", "nosuch", "--out",
                        str(tmp_path / "o")], capsys)
    assert code == 2 and "error: nosuch: no such file" in err
    assert not (tmp_path / "o").exists()


def test_sweep_file_scenarios_resolve_relative_to_the_file(tmp_path):
    from cogarch.scenario.render import render_scenario

    sub = tmp_path / "sweeps"
    sub.mkdir()
    (sub / "mine.yaml").write_text(render_scenario(chain_scenario(2, name="mine", steps=300)))
    (sub / "s.yaml").write_text("scenarios: [mine.yaml, paper-6]\nagents: [oracle]\nseeds: 1\n")
    from cogarch.experiments.sweepfile import load_sweep

    tasks = plan(load_sweep(sub / "s.yaml"), base_dir=sub)
    assert [(t.scenario_name, t.steps) for t in tasks] == [("mine", 300), ("paper-6", 20_000)]
    with pytest.raises(UsageError, match="both named 'paper-6'"):
        plan(parse_sweep("levels: [6]\nscenarios: [paper-6]\nagents: [oracle]\n"))


def test_a_second_sweep_in_the_same_folder_is_refused(tmp_path, capsys):
    """Issue 32: two sweeps on one folder both did all the work; the second now exits 2 while
    the first holds the folder's lock, and the lock is gone when a sweep ends."""
    from cogarch.experiments.sweep import LOCK
    from cogarch.files.lock import folder_lock

    spec = tmp_path / "s.yaml"
    spec.write_text(SMALL)
    out = tmp_path / "out"
    out.mkdir()
    with folder_lock(out, name=LOCK, field="out", busy="another cogarch sweep is running"):
        code, _, err = cli(["sweep", str(spec), "--out", str(out), "--workers", "1",
                            "--quiet"], capsys)
    assert code == 2, err
    assert err.startswith(f"error: --out {out}: another cogarch sweep is running"), err
    assert not (out / "runs").exists() or not any((out / "runs").iterdir())
    code, _, err = cli(["sweep", str(spec), "--out", str(out), "--workers", "1", "--quiet"],
                       capsys)
    assert code == 0, err
    assert not (out / LOCK).exists() and (out / "summary.csv").is_file()
