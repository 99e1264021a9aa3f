"""One source for the limits every command checks; a failed sweep is a CogarchError (exit 1)."""

from __future__ import annotations

import pytest

from cogarch.errors import CogarchError
from cogarch.scenario import builtin, checks, model
from tests.cli_helpers import cli


@pytest.mark.parametrize(
    "argv, message",
    [
        # reproduce once allowed 1,000 seeds where sweep files and compare allow 10,000.
        (["reproduce", "--seeds", "10001"], f"--seeds 10001: expected 1 to {model.MAX_SEEDS:,}"),
        (["compare", "paper-2", "--agents", "random", "--seeds", "10001"],
         f"--seeds 10001: expected 1 to {model.MAX_SEEDS:,}"),
        (["sweep", "--levels", "2", "--agents", "random", "--seeds", "10001"],
         f"--seeds 10001: expected 1 to {model.MAX_SEEDS:,}"),
        (["reproduce", "--levels", "201"], "--levels 201: expected distinct sizes from 1 to 200"),
        (["compare", "paper-2", "--agents", "random", "--workers", "5000"],
         f"--workers 5000: expected 1 to {model.MAX_WORKERS:,}"),
        (["sweep", "--levels", "2", "--agents", "random", "--workers", "0"],
         f"--workers 0: expected 1 to {model.MAX_WORKERS:,}"),
    ],
)
def test_every_command_checks_the_same_limits(argv, message, capsys):
    code, _, err = cli(argv, capsys)
    assert code == 2
    assert err.strip() == f"error: {message}"


def test_the_limits_live_in_one_place():
    from cogarch.experiments import sweepfile

    assert sweepfile.MAX_SEEDS is model.MAX_SEEDS and sweepfile.MAX_LEVELS is model.MAX_LEVELS
    assert builtin.MAX_CHAIN_LEVELS == model.MAX_LEVELS
    assert model.check_seed_count(model.MAX_SEEDS) == model.MAX_SEEDS
    assert model.check_workers(model.MAX_WORKERS) == model.MAX_WORKERS


def test_a_failed_sweep_is_a_cogarch_error_that_exits_1():
    from cogarch.experiments.sweep import SweepError

    assert issubclass(SweepError, CogarchError)
    assert SweepError.exit_status == 1 and CogarchError.exit_status == 2


def test_failed_run_exits_1_with_one_line(capsys, monkeypatch, tmp_path):
    from cogarch.experiments import backends

    def broken(self, tasks):
        raise RuntimeError("worker lost")
        yield  # pragma: no cover - a generator that fails on first use

    monkeypatch.setattr(backends.LocalBackend, "map_unordered", broken)
    code, _, err = cli(
        ["sweep", "--levels", "2", "--agents", "random", "--seeds", "1", "--steps", "5",
         "-w", "2", "-q", "--out", str(tmp_path / "sweep")],
        capsys,
    )
    assert code == 1
    assert err.startswith("error: a run failed (RuntimeError: worker lost)")
    assert "Traceback" not in err


def test_the_field_path_type_no_longer_shadows_pathlib():
    assert not hasattr(checks, "Path")
    assert checks.FieldPath == tuple[str | int, ...]
