"""The command line: run, validate, schema; bad input exits 2 with one message and no file."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cogarch.run.record import TIMING_KEYS
from tests.cli_helpers import cli

ROOT = Path(__file__).resolve().parent.parent


def test_run_writes_the_result_file_deterministically(tmp_path, capsys):
    records = []
    for name in ("a.json", "b.json"):
        code, out, _ = cli(["run", "paper-6", "--agent", "oracle", "--steps", "2000",
                            "--seed", "3", "--out", str(tmp_path / name)], capsys)
        assert code == 0 and "tail_pain" in out
        rec = json.loads((tmp_path / name).read_text())
        records.append({k: v for k, v in rec.items() if k not in TIMING_KEYS})
    assert records[0] == records[1]
    assert records[0]["steps"] == 2000 and records[0]["seed"] == 3


def test_run_shipped_file_with_mode_override(tmp_path, capsys):
    out = tmp_path / "r.json"
    code, _, _ = cli(["run", str(ROOT / "scenarios/paper-10.yaml"), "--agent", "random",
                      "--mode", "normal", "--steps", "500", "--quiet", "--out", str(out)], capsys)
    assert code == 0
    rec = json.loads(out.read_text())
    assert rec["scenario"] == "paper-10" and rec["mode"] == "normal"


@pytest.mark.parametrize(
    "argv, message",
    [
        (["run", "--agent", "nobody"], "unknown agent 'nobody'"),
        (["run", "--agent", "random", "--mode", "sideways"], "--mode 'sideways'"),
        (["run", "--agent", "random", "--steps", "0"], "--steps 0"),
        (["run", "--agent", "random", "--seed", "-1"], "--seed -1"),
        (["run", "no-such-file.yaml", "--agent", "random"], "no-such-file.yaml"),
    ],
)
def test_bad_arguments_exit_2_with_one_message(argv, message, capsys):
    code, out, err = cli(argv, capsys)
    assert code == 2
    assert message in err
    assert "Traceback" not in err + out


def test_bad_scenario_leaves_no_result_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: 1\nname: x\nsteps: 10\nsensors: [A]\nmotors: [B]\n"
                   "pains: {p: {rate: -1}}\nrules: [{sensor: A, motor: B, relieves: p}]\n")
    out = tmp_path / "r.json"
    code, _, err = cli(["run", str(bad), "--agent", "random", "--out", str(out)], capsys)
    assert code == 2
    assert f"{bad}:6:" in err and "pains.p.rate" in err
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


def test_unwritable_out_is_refused_before_the_run(tmp_path, capsys):
    code, _, err = cli(["run", "--agent", "random", "--out", str(tmp_path / "no/dir/r.json")],
                       capsys)
    assert code == 2 and "does not exist" in err


def test_validate_ok_and_failing(tmp_path, capsys):
    files = sorted(str(p) for p in (ROOT / "scenarios").glob("*.yaml"))
    code, out, _ = cli(["validate", *files], capsys)
    assert code == 0 and out.count(": ok") == len(files)
    bad = tmp_path / "dup.yaml"
    bad.write_text("format: 1\nformat: 1\n")
    code, _, err = cli(["validate", files[0], str(bad)], capsys)
    assert code == 2 and f"{bad}:2:1" in err


def test_schema_is_json_schema_of_the_format(capsys):
    code, out, _ = cli(["schema"], capsys)
    doc = json.loads(out)
    assert code == 0 and doc["title"].startswith("cogarch scenario")
    assert {"sensors", "motors", "rules", "pains"} <= set(doc["properties"])
    assert doc["additionalProperties"] is False


def test_python_dash_m_is_the_same_program():
    proc = subprocess.run([sys.executable, "-m", "cogarch", "run", "--agent", "nobody"],
                          check=False, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2 and "unknown agent" in proc.stderr
