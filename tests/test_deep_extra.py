"""Without the ``rl`` extra, ``--agent dqn|ppo`` is a usage error (exit 2), not a traceback."""

from __future__ import annotations

import importlib.util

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
