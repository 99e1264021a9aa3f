"""Without the ``rl`` extra, ``--agent dqn|ppo`` is a usage error (exit 2), not a traceback."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys

import pytest

from cli_helpers import cli
from cogarch.agents.deep import torchutil


@pytest.mark.parametrize(("name", "missing"), [("dqn", "torch"), ("ppo", "sb3_contrib")])
def test_run_without_the_extra_exits_2(name, missing, monkeypatch, capsys):
    real = importlib.util.find_spec
    monkeypatch.setattr(
        torchutil.importlib.util, "find_spec", lambda m: None if m == missing else real(m)
    )
    code, out, err = cli(["run", "paper-6", "--agent", name, "--steps", "10"], capsys)
    assert code == 2
    assert f"--agent {name} needs" in err and "pip install 'cogarch[rl]'" in err
    assert "Traceback" not in err + out


def test_parameters_and_the_observation_need_no_gymnasium():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"  # as if not installed
        "from cogarch.agents import agent_params\n"
        "assert agent_params('dqn', {'learning_starts': 5}).learning_starts == 5\n"
        "import cogarch.gym as g\n"
        "from cogarch.rl import ObservationLayout\n"
        "try:\n    g.CogarchEnv\nexcept ImportError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert "cogarch.gym needs gymnasium: pip install 'cogarch[gym]'" in out


@pytest.mark.parametrize("command", ["sweep", "compare"])
def test_sweep_and_compare_without_the_rl_extra_exit_2_up_front(
    command, monkeypatch, capsys, tmp_path
):
    """Issue 25's attack, finding F18 and issue 22 item 5:
    --set read like a scenario file, clear messages."""
    import importlib.util

    from cogarch.agents.deep import torchutil

    real = importlib.util.find_spec
    monkeypatch.setattr(torchutil.importlib.util, "find_spec",
                        lambda m: None if m == "stable_baselines3" else real(m))
    out = tmp_path / "o"
    args = (["sweep", "--levels", "2", "--modes", "normal"] if command == "sweep"
            else ["compare", "paper-6"])
    code, _, err = cli([*args, "--agents", "oracle,dqn", "--seeds", "1", "--steps", "20",
                        "--quiet", "--out", str(out)], capsys)
    assert code == 2, err
    # torch is named too where it is missing as well (the README's set-up has no rl extra)
    assert re.search(r"dqn needs (torch, )?stable-baselines3: pip install 'cogarch\[rl\]'", err)
    assert not out.exists()
