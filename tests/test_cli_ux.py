"""The command line as a new user meets it: version, help, messages, output off a terminal.

Every test here runs the CLI in-process with stdout and stderr captured (not a terminal) and
with COLUMNS=80 in the environment: nothing a user reads or pastes may be cut or wrapped.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from cli_helpers import cli

from cogarch import __version__

ROOT = Path(__file__).resolve().parent.parent
GRAPH6 = str(ROOT / "knowledge" / "paper-6.json")


@pytest.fixture(autouse=True)
def _eighty_columns(monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")


def test_version(capsys):
    assert cli(["--version"], capsys) == (0, f"cogarch {__version__}\n", "")


@pytest.mark.parametrize("command", [
    [], ["run"], ["validate"], ["schema"], ["sweep"], ["compare"], ["reproduce"], ["graph"],
    ["graph", "show"], ["graph", "check"], ["graph", "export"], ["trace"], ["trace", "show"],
])
def test_help_has_no_type_tags_and_plain_argument_names(command, capsys):
    code, out, _ = cli([*command, "--help"], capsys)
    assert code == 0
    assert not re.search(r"<(bool|str|int|float|path|list\[\w+\])>", out), out
    assert "{" not in out.splitlines()[0] and "[[" not in out
    assert "╭" not in out  # plain help, no boxes


def test_help_spells_arguments_the_usual_way(capsys):
    assert cli(["validate", "--help"], capsys)[1].startswith(
        "Usage: cogarch validate [OPTIONS] FILE...\n")
    assert cli(["run", "--help"], capsys)[1].startswith("Usage: cogarch run [OPTIONS] [SCENARIO]\n")
    assert cli(["sweep", "--help"], capsys)[1].startswith(
        "Usage: cogarch sweep [OPTIONS] [SWEEP.yaml]\n")
    out = cli(["run", "--help"], capsys)[1]
    assert "--steps N " in out and "--trace-steps A:B " in out and "-q, --quiet " in out


def test_a_trace_line_off_a_terminal_is_never_wrapped(capsys):
    code, out, _ = cli(["run", "paper-6", "--quiet", "--trace-steps", "0:40"], capsys)
    assert code == 0
    lines = out.splitlines()
    # A wrapped line would start in column 0 without being a step's head line.
    assert all(ln.startswith(("step ", "  ")) for ln in lines)
    assert max(len(ln) for ln in lines) > 80  # there are long lines, and they stay whole
    assert any(re.fullmatch(r"  why      \w+: .+", ln) and len(ln) > 80 for ln in lines)


def test_warm_start_note_says_what_was_copied(capsys):
    code, _, err = cli(["run", "paper-6", "--steps", "5", "--quiet", "--load-graph", GRAPH6],
                       capsys)
    assert code == 0
    assert err == (f"note: warm start from {GRAPH6} (learned on paper-6): copied 32 of its 33 "
                   "nodes and edges (1 already known)\n")


def test_a_graph_from_an_unrelated_world_is_refused(tmp_path, capsys):
    path = tmp_path / "thirst.yaml"
    path.write_text("format: 1\nname: thirst\nsteps: 10\nsensors: [Well]\nmotors: [Drink]\n"
                    "pains:\n  thirst: {rate: 0.02}\nrules:\n"
                    "  - {sensor: Well, motor: Drink, relieves: thirst}\n")
    out_file = tmp_path / "r.json"
    code, out, err = cli(["run", str(path), "--quiet", "--load-graph", GRAPH6, "--out",
                          str(out_file)], capsys)
    assert code == 2 and out == ""
    assert err.startswith(f"error: --load-graph {GRAPH6}: nothing in it names anything in this "
                          f"scenario (warm start from {GRAPH6} (learned on paper-6): copied 0 of "
                          "its 33 nodes and edges, 33 ignored")
    assert "a graph learned on another world cannot start this one" in err
    assert not out_file.exists()


def test_reading_a_drawing_format_names_only_the_readable_ones(tmp_path, capsys):
    code, _, err = cli(["graph", "show", str(tmp_path / "g.txt")], capsys)
    assert code == 2
    assert err == (f"error: {tmp_path / 'g.txt'}: unknown graph format '.txt' (readable formats: "
                   ".json, .graphml, .gexf)\n")
    code, _, err = cli(["graph", "export", GRAPH6, str(tmp_path / "g.txt")], capsys)
    assert code == 2 and "(known: .json, .graphml, .gexf, .dot, .mmd)" in err


def test_live_off_a_terminal_prints_one_frame_then_the_summary_on_its_own_line(capsys):
    code, out, _ = cli(["run", "paper-6", "--steps", "300", "--live"], capsys)
    assert code == 0
    lines = out.splitlines()
    bottom = next(i for i, ln in enumerate(lines) if ln.startswith("╰"))
    assert lines[bottom].endswith("╯")  # the panel's border line holds nothing else
    assert lines[bottom + 1].strip() == "ml on paper-6 (graded)"  # the summary's title
    assert sum(ln.startswith("╭") for ln in lines) == 1  # one frame
    assert max(len(ln) for ln in lines) < 200  # the panel is as wide as its content
