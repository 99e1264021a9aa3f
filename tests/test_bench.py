"""tools/bench/bench.py runs on a tiny setting and writes the documented keys; no speed is asserted.

The artlib peer is checked where artlib is installed; the missing-artlib path is checked
everywhere, by shadowing artlib with a package that fails to import.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from cogarch.agents import AGENTS

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "tools" / "bench" / "bench.py"
TINY = ["--quick", "--steps", "500", "--levels", "6", "--repeats", "1", "--artlib-steps", "4"]
AGENT_KEYS = {"world": "random", "oracle": "oracle", "ml": "ml", "falcon": "falcon", "q": "q",
              "dyna": "dyna"}


def artlib_installed() -> bool:
    try:
        importlib.import_module("artlib")
    except Exception:
        return False
    return True


def run_bench(tmp: Path, *args: str, env: dict[str, str] | None = None) -> tuple[Any, Any]:
    out = tmp / "bench.json"
    proc = subprocess.run(
        [sys.executable, str(BENCH), *args, "--json", str(out)],
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=180,
    )
    return proc, (json.loads(out.read_text()) if out.exists() else None)


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_under_test", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while being built
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_tiny_run_writes_every_key(tmp_path: Path) -> None:
    proc, data = run_bench(tmp_path, *TINY)
    assert proc.returncode == 0, proc.stderr
    for key in [*AGENT_KEYS, "artlib_td_falcon", "falcon_vs_artlib", "artlib_error", "machine",
                "targets", "scaling", "details", "falcon_stress"]:
        assert key in data, key
    for key, name in AGENT_KEYS.items():
        value = data[key]["paper-6"]
        if name in AGENTS:
            assert value > 0, key
            assert data["details"][key]["paper-6"]["peak_traced_mib"] > 0
            assert data["scaling"]["levels"][key]["6"]["steps"] == 500
        else:
            assert value is None and key in data["missing_agents"]
    if "falcon" in AGENTS:
        assert data["details"]["falcon"]["paper-6"]["categories"] >= 1
        steps, categories, rate = data["falcon_stress"]["by_step"][-1]
        assert steps == 500 and categories >= 1 and rate > 0
    m = data["machine"]
    assert m["nproc"] >= 1 and m["python"] and m["versions"]["numpy"] == np.__version__
    if artlib_installed():
        assert data["artlib_error"] is None
        assert data["artlib_td_falcon"]["paper-6"] > 0
        for case in data["artlib_cases"]:
            assert case["artlib"]["steps"] == 4
            # rho_A = 1.0 on artlib's complement-coded one-hot: each node codes one action.
            assert case["artlib"]["actions_per_node"] == 1
        if "falcon" in AGENTS:
            case = data["artlib_cases"][0]
            assert (case["scenario"], case["mode"]) == ("paper-6", "normal")
            assert data["falcon_vs_artlib"] == pytest.approx(
                case["falcon"]["steps_per_second"] / case["artlib"]["steps_per_second"], rel=0.02)
    else:
        assert data["artlib_td_falcon"]["paper-6"] is None
        assert "artlib" in data["artlib_error"]
    assert "| world |" in proc.stdout  # the markdown tables of docs/performance.md


def test_missing_artlib_gives_null_and_the_reason(tmp_path: Path) -> None:
    shadow = tmp_path / "shadow" / "artlib"
    shadow.mkdir(parents=True)
    (shadow / "__init__.py").write_text("raise ImportError('artlib blocked by the test')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(shadow.parent), str(ROOT)]))
    proc, data = run_bench(tmp_path, *TINY, "--agents", "world", env=env)
    assert proc.returncode == 0, proc.stderr
    assert data["skipped_agents"] == [k for k in AGENT_KEYS if k != "world"]
    assert data["oracle"]["paper-6"] is None
    assert data["artlib_td_falcon"] == {"paper-6": None}
    assert data["falcon_vs_artlib"] is None
    assert "artlib blocked by the test" in data["artlib_error"]
    assert "pip install" in data["artlib_error"]
    assert data["world"]["paper-6"] > 0  # the rest of the benchmark still ran


@pytest.mark.parametrize("bad", [["--steps", "0"], ["--levels", "x"], ["--agents", "mll"]])
def test_bad_arguments_exit_2(bench: ModuleType, bad: list[str], capsys: Any) -> None:
    with pytest.raises(SystemExit) as exc:
        bench.main(bad)
    assert exc.value.code == 2
    assert "error:" in capsys.readouterr().err


def test_unwritable_json_exits_2_before_running(bench: ModuleType, tmp_path: Path,
                                                capsys: Any) -> None:
    assert bench.main([*TINY, "--json", str(tmp_path / "no" / "such" / "b.json")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "[bench" not in err  # nothing was measured


def test_overrides_shrink_the_plan(bench: ModuleType) -> None:
    plan, _ = bench.parse_args(["--quick", "--steps", "2000", "--levels", "6,10",
                                "--artlib-steps", "7"])
    assert plan.steps == plan.scaling_steps == 2000 and plan.stress_steps == 2000
    assert plan.lengths == (1000, 2000)
    assert plan.levels == plan.scaling_levels == (6, 10)
    assert plan.artlib and all(c.steps == 7 and c.levels == 6 for c in plan.artlib)
    full, _ = bench.parse_args([])
    assert full.lengths[-1] == 100_000 and full.scaling_levels == (6, 10, 14, 18)


@pytest.mark.slow
@pytest.mark.rl
def test_deep_rows_time_the_env_beside_the_world_and_each_deep_agent(tmp_path: Path) -> None:
    pytest.importorskip("sb3_contrib")
    proc, data = run_bench(tmp_path, "--deep", "--levels", "6", "--steps", "200",
                           "--repeats", "1")
    assert proc.returncode == 0, proc.stderr
    row = data["deep"]["levels"]["6"]
    for key in ("world", "env", "gym.make"):
        assert row[key] > 0, key
    assert row["env_vs_world"] == pytest.approx(row["env"] / row["world"], rel=0.01)
    for name in ("dqn", "ppo"):
        assert row[name]["steps"] == 200 and row[name]["steps_per_second"] > 0
    assert "| 6 |" in proc.stdout and "--deep" in data["plan"]["command"]


@pytest.mark.slow
def test_scale_part_writes_rows_with_ratios_and_a_plot(tmp_path: Path) -> None:
    out, png = tmp_path / "scale.json", tmp_path / "growth.png"
    proc = subprocess.run(
        [sys.executable, str(BENCH), "--scale", "--levels", "6", "--agents",
         "world,loop,random,ml,q",
         "--steps", "300", "--learn-levels", "6", "--learn-budget", "5",
         "--json", str(out), "--plot", str(png)],
        capture_output=True, text=True, cwd=ROOT, timeout=180,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    rows = data["speed"]["rows"]["6"]
    assert rows["world"]["steps_per_cpu_second_ratio"] == 1.0
    assert rows["ml"]["peak_rss_mb"] > 0 and rows["q"]["steps_per_second"] > 0
    # every row divided by the world step alone; a learner is far slower than it
    assert all(rows[n]["steps_per_cpu_second_ratio"] > 0 for n in ("loop", "random", "ml", "q"))
    assert rows["ml"]["steps_per_cpu_second_ratio"] < 1.0
    learned = data["learn"]["rows"]
    from cogarch.run.loop import run_spec
    from cogarch.run.spec import RunSpec
    from cogarch.scenario.builtin import chain_scenario

    alone = run_spec(RunSpec.build(chain_scenario(6), agent="ml", mode="normal", seed=1))
    assert learned["normal"]["6"]["learned_all_at"] == alone.record["learned_all_at"]  # as run
    assert learned["graded"]["6"]["learned_all_at"] is not None
    assert png.stat().st_size > 0 and "| world (baseline) |" in proc.stdout


def test_scale_bad_arguments_exit_2(bench: ModuleType) -> None:
    with pytest.raises(SystemExit) as exc:
        bench.main(["--scale", "--levels", "6,x"])
    assert exc.value.code == 2
