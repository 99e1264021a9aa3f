"""``cogarch reproduce``'s request: one source for the options, the setup and the printed line."""

from __future__ import annotations

import inspect
import shlex
from dataclasses import fields
from pathlib import Path

import pytest

from cogarch.cli.app import load_command
from cogarch.cli.common import flag
from cogarch.cli.reproduce_request import NOT_IN_LINE, ReproduceRequest
from cogarch.errors import UsageError
from cogarch.paper import reproduce as rp

#: A value other than the default for every field the line writes (checked sizes of a
#: reproduction of chains 2, 3 and 6).
EVERY = {
    "workers": 3, "seeds": 2, "work": Path("my runs"), "docs": Path("out"), "base_seed": 7,
    "levels": "2,3,6", "steps": 700, "baseline": "q", "rl_agents": "dyna,q",
    "exact_levels": "2", "surface_levels": "3", "surface_intervals": "10,50",
    "surface_seeds": "0,5", "distractor_levels": "none", "calibration_levels": "6",
    "tune_levels": "3,6", "tune_trials": 5, "tune_seeds": 2, "deep_tune_levels": "none",
    "deep_tune_trials": 2, "deep_tune_seeds": 3, "tabular_tune_trials": 5, "budgets": "8,16",
    "experience": "1,2",
    "experience_long_levels": "6",
}


def _line(request: ReproduceRequest) -> str:
    return request.written(request.setup()).command_line()


def _parsed(line: str) -> ReproduceRequest:
    """The request the command's own parser makes of a printed line."""
    words = shlex.split(line)
    assert words[:2] == ["cogarch", "reproduce"]
    ctx = load_command("reproduce").make_context("reproduce", words[2:])
    return ReproduceRequest(**ctx.params)


def test_every_field_is_a_parameter_of_the_command_with_the_same_default():
    from cogarch.cli.reproduce_cmd import reproduce

    params = inspect.signature(reproduce).parameters
    assert list(params) != [] and set(params) == {f.name for f in fields(ReproduceRequest)}
    for f in fields(ReproduceRequest):
        assert params[f.name].default == f.default, f.name


def test_every_field_is_in_the_line_or_said_not_to_be():
    assert set(EVERY) | NOT_IN_LINE == {f.name for f in fields(ReproduceRequest)}
    line = _line(ReproduceRequest(**EVERY))
    words = shlex.split(line)
    for name in set(EVERY) - {"baseline"}:  # the baseline is written first of --rl-agents
        assert flag(name) in words, name
    assert "--rl-agents q,dyna" in line and "--work 'my runs'" in line
    assert not any(flag(name) in words for name in NOT_IN_LINE)


def test_the_printed_line_round_trips_through_the_commands_parser():
    request = ReproduceRequest(**EVERY, tuned_params=Path("tp"), quiet=True)
    line = _line(request)
    again = _parsed(line)
    assert again.setup() == request.setup()
    assert _line(again) == line
    assert _parsed(_line(ReproduceRequest())) == ReproduceRequest()


def test_defaults_given_as_flags_are_left_out_of_the_line():
    request = ReproduceRequest(levels="6, 10,14,18", exact_levels="2,3,4", tune_trials=12,
                               rl_agents=",".join(rp.RL_AGENTS), surface_levels="none")
    assert _line(request) == "cogarch reproduce --seeds 5 --workers 2 --surface-levels none"


def test_the_plan_prints_the_line_of_its_checked_request(tmp_path):
    plan = ReproduceRequest(levels="2,3", rl_agents="q", workers=1, work=tmp_path / "w",
                            docs=tmp_path / "d").check()
    assert plan.request.levels == "2,3" and plan.setup.rl_agents == ("q",)
    assert plan.command.startswith("cogarch reproduce --seeds 5 --workers 1 --work ")
    assert not (tmp_path / "d").exists()  # checking makes no folder


@pytest.mark.parametrize(("options", "message"), [
    ({"levels": "3,3"}, "--levels 3,3: expected distinct sizes"),
    ({"calibration_levels": "14", "levels": "6"}, "--calibration-levels 14: 14 not among"),
    ({"tune_trials": 0}, "--tune-trials 0: expected 1 to"),
    ({"baseline": "ml"}, "--baseline ml: the RL agents must be other agents than ML"),
])
def test_a_bad_flag_is_named(options, message):
    with pytest.raises(UsageError, match=message):
        ReproduceRequest(**options).setup()


@pytest.mark.parametrize(("options", "message"), [
    ({"storage": "sqlite:///x.db"}, "--studies keeps the study.db files"),
    ({"fresh": True}, "--fresh deletes the studies that --studies would rebuild"),
])
def test_studies_archives_refuse_a_storage_or_fresh(tmp_path, options, message):
    with pytest.raises(UsageError, match=message):
        ReproduceRequest(levels="2", rl_agents="q", work=tmp_path / "w", docs=tmp_path / "d",
                         studies=tmp_path / "s", **options).check()


def test_studies_archives_must_go_to_a_folder(tmp_path):
    (tmp_path / "s").write_text("x")
    with pytest.raises(UsageError, match="--studies .*: is not a folder"):
        ReproduceRequest(levels="2", rl_agents="q", work=tmp_path / "w", docs=tmp_path / "d",
                         studies=tmp_path / "s").check()
