"""``--help`` as a new user reads it: generated lists, FILE metavars, no markup left over."""

from __future__ import annotations

import pytest
from cli_helpers import cli

from cogarch.agents import AGENTS
from cogarch.scenario.model import MAX_LEVELS

COMMANDS = [["run"], ["validate"], ["schema"], ["compare"], ["reproduce"], ["sweep"],
            ["graph"], ["graph", "show"], ["graph", "check"], ["graph", "export"], ["trace"],
            ["trace", "show"]]


def _help(argv: list[str], capsys) -> str:
    code, out, err = cli([*argv, "--help"], capsys)
    assert code == 0, err
    return " ".join(out.split())  # as one line: wrapping depends on the width


def test_run_agent_help_lists_every_registered_agent_and_both_other_forms(capsys):
    text = _help(["run"], capsys)
    agent = text.split("--agent AGENT", 1)[1].split("--mode", 1)[0]
    for name in AGENTS:
        assert f" {name}," in agent or f" {name} " in agent, name
    assert "NAME@PRESET" in agent and "package.module:Class" in agent


@pytest.mark.parametrize("command", [["run"], ["compare"]])
def test_scenario_help_names_every_built_in_chain_and_files(command, capsys):
    text = _help(command, capsys)
    assert f"paper-N, N from 1 to {MAX_LEVELS}" in text and "scenario file (.yaml)" in text


def test_file_options_show_file(capsys):
    text = _help(["run"], capsys)
    for flag in ("--checkpoint", "--resume", "--load-graph", "--save-graph", "--trace-file"):
        assert f"{flag} FILE " in text, flag


@pytest.mark.parametrize("command", COMMANDS, ids=" ".join)
def test_no_help_shows_raw_markup(command, capsys):
    text = _help(command, capsys)
    assert "``" not in text and ":func:" not in text and ":mod:" not in text


def test_reproduce_says_what_none_means(capsys):
    text = _help(["reproduce"], capsys)
    assert "'none' to skip them" in text and "computed exactly" in text
