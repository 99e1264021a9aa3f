"""tools/bench.py runs on a tiny setting and writes the documented keys; no speed is asserted.

The artlib peer is checked only where artlib is installed; the missing-artlib path is checked
everywhere by shadowing artlib with a package that fails to import.
"""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from cogarch.agents import AGENTS

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "tools" / "bench.py"
TINY = ["--quick", "--steps", "1000", "--levels", "6", "--repeats", "1", "--artlib-steps", "3"]
AGENT_KEYS = {"world": "random", "oracle": "oracle", "ml": "ml", "falcon": "falcon", "q": "q"}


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
        capture_output=True, text=True, env=env, cwd=ROOT, timeout=120,
    )
    return proc, (json.loads(out.read_text()) if out.exists() else None)


def test_tiny_run_writes_every_key(tmp_path: Path) -> None:
    proc, data = run_bench(tmp_path, *TINY)
    assert proc.returncode == 0, proc.stderr
    for key in [*AGENT_KEYS, "artlib_td_falcon", "falcon_vs_artlib", "artlib_error", "machine",
                "targets", "scaling", "details"]:
        assert key in data, key
    for key, name in AGENT_KEYS.items():
        value = data[key]["paper-6"]
        if name in AGENTS:
            assert value > 0, key
            assert data["details"][key]["paper-6"]["peak_traced_mib"] > 0
        else:
            assert value is None and key in data["missing_agents"]
    m = data["machine"]
    assert m["nproc"] >= 1 and m["python"] and m["versions"]["numpy"] == np.__version__
    if artlib_installed():
        assert data["artlib_error"] is None
        assert data["artlib_td_falcon"]["paper-6"] > 0
        assert data["artlib_cases"][0]["artlib"]["steps"] == 3
        if "falcon" in AGENTS:
            case = data["artlib_cases"][0]
            assert data["falcon_vs_artlib"] == pytest.approx(
                case["falcon"]["steps_per_second"] / case["artlib"]["steps_per_second"], rel=0.02)
            assert data["details"]["falcon"]["paper-6"]["categories"] >= 1
    else:
        assert data["artlib_td_falcon"]["paper-6"] is None
        assert "artlib" in data["artlib_error"]
    assert "| world |" in proc.stdout  # the markdown tables of docs/performance.md


def test_missing_artlib_gives_null_and_the_reason(tmp_path: Path) -> None:
    shadow = tmp_path / "shadow" / "artlib"
    shadow.mkdir(parents=True)
    (shadow / "__init__.py").write_text("raise ImportError('artlib blocked by the test')\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(shadow.parent), str(ROOT)]))
    proc, data = run_bench(tmp_path, *TINY, env=env)
    assert proc.returncode == 0, proc.stderr
    assert data["artlib_td_falcon"] == {"paper-6": None}
    assert data["falcon_vs_artlib"] is None
    assert "artlib blocked by the test" in data["artlib_error"]
    assert "pip install" in data["artlib_error"]
    assert data["world"]["paper-6"] > 0  # the rest of the benchmark still ran


@pytest.mark.parametrize("bad", [["--steps", "0"], ["--levels", "x"]])
def test_bad_arguments_exit_2(tmp_path: Path, bad: list[str]) -> None:
    proc, data = run_bench(tmp_path, *bad)
    assert proc.returncode == 2 and data is None
    assert "Traceback" not in proc.stderr


def test_unwritable_json_exits_2_before_running(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, str(BENCH), *TINY, "--json", str(tmp_path / "no" / "such" / "b.json")],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )
    assert proc.returncode == 2
    assert "does not exist" in proc.stderr and "Traceback" not in proc.stderr


def test_artlib_peer_codes_one_action_per_node() -> None:
    pytest.importorskip("artlib")
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        import artlib_peer
    finally:
        sys.path.remove(str(ROOT / "tools"))
    from cogarch.runner import run
    from cogarch.scenario.builtin import chain_scenario

    runs = []
    for _ in range(2):
        peer = artlib_peer.ArtlibTDFalcon()
        result = run(chain_scenario(3), peer, mode="normal", steps=40, seed=3)
        runs.append(result.pain)
        action_w = np.array(peer.td.fusion_art.modules[1].W)
        n = action_w.shape[1] // 2
        # rho_A = 1.0 on the complement-coded one-hot: every node holds exactly one action.
        assert np.all(action_w[:, :n].sum(axis=1) == 1.0)
        assert peer.n_categories >= 2
        q = peer.q_values(result.world.step(0))
        assert np.all((q >= 0.0) & (q <= 1.0))
    assert np.array_equal(runs[0], runs[1])  # same seed, same run
